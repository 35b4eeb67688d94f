"""The paper's evaluation as a plain function: nuScenes-style AP by range, TP errors, DS.

Definitions (the paper, and the authors' evaluation code):

- matching by xy centre distance at thresholds {0.5, 1, 2, 4} m; AP from 101 recall
  points with min recall = min precision = 0.1 (nuScenes ``calc_ap``);
- ATE, ASE, AOE of the matches at the 2 m threshold (nuScenes ``calc_tp``);
- range buckets [lo, hi) of xy distance from the ego; ground truth AND predictions are
  both filtered by range before matching, each bucket evaluated on its own;
- ground truth with fewer than ``min_gt_points`` LiDAR points (default 1: none; the
  nuScenes devkit's ``filter_eval_boxes``) is not evaluated; a negative count (unknown)
  is evaluated;
- per bucket: mAP = mean over classes of the mean AP over thresholds; mATE/mASE/mAOE =
  NaN-mean over classes; DS = (3 mAP + sum over the three of (1 - min(1, err))) / 6.
- a class without ground truth in a bucket gets AP 0 and errors 1, as the devkit's
  ``no_predictions`` gives and the authors' tables use (``empty_class='zero'``); with
  ``empty_class='nan'`` it is left out of the means instead.
"""
from collections import OrderedDict
from typing import Sequence, Tuple

import numpy as np
from nuscenes.eval.detection.algo import calc_ap, calc_tp

from ..structures import enough_lidar_points
from .accumulate import accumulate_class
from .frame_boxes import FrameBoxes

__all__ = ['evaluate_detections', 'DEFAULT_RANGES', 'TP_METRICS']

DEFAULT_RANGES = (('0-30', 0.0, 30.0), ('30-50', 30.0, 50.0), ('0-50', 0.0, 50.0))
TP_METRICS = OrderedDict(ATE='trans_err', ASE='scale_err', AOE='orient_err')


def _class_arrays(frames, cls, lo, hi, is_gt, min_gt_points=1):
    """Concatenate one class's boxes in [lo, hi) over frames, keeping their order."""
    frame_idx, xy, size, yaw, score = [], [], [], [], []
    for f, boxes in enumerate(frames):
        if boxes is None or len(boxes) == 0:
            continue
        dist = boxes.ego_dist()
        mask = (boxes.labels == cls) & (dist >= lo) & (dist < hi)
        if is_gt and boxes.num_pts is not None:
            mask &= enough_lidar_points(boxes.num_pts, min_gt_points)
        if not mask.any():
            continue
        frame_idx.append(np.full(int(mask.sum()), f, dtype=np.int64))
        xy.append(boxes.centers[mask, :2] - boxes.ego_xy)
        size.append(boxes.sizes[mask])
        yaw.append(boxes.yaws[mask])
        if not is_gt:
            score.append(boxes.scores[mask])
    if not frame_idx:
        out = dict(frame=np.zeros(0, np.int64), xy=np.zeros((0, 2)), size=np.zeros((0, 3)),
                   yaw=np.zeros(0))
        if not is_gt:
            out['score'] = np.zeros(0)
        return out
    out = dict(frame=np.concatenate(frame_idx), xy=np.concatenate(xy),
               size=np.concatenate(size), yaw=np.concatenate(yaw))
    if not is_gt:
        out['score'] = np.concatenate(score)
    return out


def _detection_score(mean_ap, mtp):
    """DS = (3 mAP + sum(1 - min(1, err))) / 6; NaN if any term is NaN (as the devkit)."""
    terms = [mean_ap] + list(mtp.values())
    if not np.all(np.isfinite(terms)):
        return float('nan')
    return float((3 * mean_ap + sum(1 - min(1.0, v) for v in mtp.values())) / 6)


def evaluate_detections(gts: Sequence[FrameBoxes], preds: Sequence[FrameBoxes],
                        class_names: Sequence[str],
                        dist_ths: Sequence[float] = (0.5, 1.0, 2.0, 4.0),
                        dist_th_tp: float = 2.0,
                        ranges: Sequence[Tuple[str, float, float]] = DEFAULT_RANGES,
                        main_range: str = '0-50', min_recall: float = 0.1,
                        min_precision: float = 0.1, empty_class: str = 'zero',
                        with_curves: bool = True, min_gt_points: int = 1) -> dict:
    """Evaluate predictions against ground truth, per class and range bucket.

    Args:
        gts (Sequence[FrameBoxes]): Ground truth, one entry per evaluated frame.
        preds (Sequence[FrameBoxes]): Predictions (with ``scores``); each token must be one
            of the ground-truth tokens; frames without predictions may be left out.
        class_names (Sequence[str]): Names of label indices 0..C-1.
        dist_ths (Sequence[float]): Matching thresholds in metres.
        dist_th_tp (float): Threshold at which the TP errors are computed; must be one of
            ``dist_ths``.
        ranges (Sequence[tuple[str, float, float]]): (name, lo, hi) buckets [lo, hi).
        main_range (str): Bucket of the headline mAP, TP errors and DS.
        min_recall (float): nuScenes min recall. Defaults to 0.1.
        min_precision (float): nuScenes min precision. Defaults to 0.1.
        empty_class (str): 'zero' (AP 0, errors 1, counted in the means; the authors' way)
            or 'nan' (NaN, left out of the means).
        with_curves (bool): Also return the precision-recall curves.
        min_gt_points (int): Ground truth with fewer LiDAR points is not evaluated
            (negative counts, unknown, are). Defaults to 1 (the devkit's rule).

    Returns:
        dict: ``AP`` {range: {class: {threshold: AP}}}, ``mAP_class`` {range: {class:
        mean AP over thresholds}}, ``mAP`` {range: float}, ``TP`` {range: {class: {'ATE',
        'ASE', 'AOE'}}}, ``mTP`` {range: {...}}, ``DS`` {range: float}, ``num_gt`` and
        ``num_pred`` {range: {class: int}}, ``main`` {'mAP', 'ATE', 'ASE', 'AOE', 'DS'} of
        the main range, and with ``with_curves`` ``curves`` {range: {class: {threshold:
        {'recall', 'precision'}}}} (101 points each).
    """
    if empty_class not in ('zero', 'nan'):
        raise ValueError(f"empty_class must be 'zero' or 'nan', got {empty_class!r}")
    if dist_th_tp not in dist_ths:
        raise ValueError(f'dist_th_tp {dist_th_tp} is not one of dist_ths {dist_ths}')
    names = [r[0] for r in ranges]
    if main_range not in names:
        raise ValueError(f'main_range {main_range!r} is not one of the ranges {names}')
    tokens = [g.token for g in gts]
    if len(set(tokens)) != len(tokens):
        raise ValueError('ground-truth tokens are not unique')
    index = {t: i for i, t in enumerate(tokens)}
    pred_by_frame = [None] * len(gts)
    for p in preds:
        if p.token not in index:
            raise ValueError(f'prediction for frame {p.token!r}, which has no ground truth '
                             'entry (frames must be the same set)')
        if p.scores is None:
            raise ValueError(f'predictions of frame {p.token!r} have no scores')
        if pred_by_frame[index[p.token]] is not None:
            raise ValueError(f'two prediction entries for frame {p.token!r}')
        pred_by_frame[index[p.token]] = p

    res = dict(AP={}, mAP_class={}, mAP={}, TP={}, mTP={}, DS={}, num_gt={}, num_pred={})
    if with_curves:
        res['curves'] = {}
    for name, lo, hi in ranges:
        ap_r, map_r, tp_r, ngt_r, npred_r, curves_r = {}, {}, {}, {}, {}, {}
        for c, cls in enumerate(class_names):
            gt_c = _class_arrays(gts, c, lo, hi, is_gt=True, min_gt_points=min_gt_points)
            pred_c = _class_arrays(pred_by_frame, c, lo, hi, is_gt=False)
            ngt_r[cls], npred_r[cls] = len(gt_c['frame']), len(pred_c['frame'])
            empty = ngt_r[cls] == 0 and empty_class == 'nan'
            ap_r[cls], curves_r[cls] = {}, {}
            for th in dist_ths:
                md = accumulate_class(gt_c, pred_c, th)
                ap_r[cls][th] = np.nan if empty else calc_ap(md, min_recall, min_precision)
                if with_curves:
                    curves_r[cls][th] = dict(recall=md.recall.tolist(),
                                             precision=md.precision.tolist())
                if th == dist_th_tp:
                    tp_r[cls] = {k: (np.nan if empty else calc_tp(md, min_recall, attr))
                                 for k, attr in TP_METRICS.items()}
            map_r[cls] = float(np.mean(list(ap_r[cls].values())))
        res['AP'][name], res['mAP_class'][name], res['TP'][name] = ap_r, map_r, tp_r
        res['num_gt'][name], res['num_pred'][name] = ngt_r, npred_r
        vals = [v for v in map_r.values() if np.isfinite(v)]
        res['mAP'][name] = float(np.mean(vals)) if vals else float('nan')
        res['mTP'][name] = {}
        for k in TP_METRICS:
            errs = [tp_r[c][k] for c in class_names if np.isfinite(tp_r[c][k])]
            res['mTP'][name][k] = float(np.mean(errs)) if errs else float('nan')
        res['DS'][name] = _detection_score(res['mAP'][name], res['mTP'][name])
        if with_curves:
            res['curves'][name] = curves_r
    res['main'] = dict(range=main_range, mAP=res['mAP'][main_range],
                       **res['mTP'][main_range], DS=res['DS'][main_range])
    return res
