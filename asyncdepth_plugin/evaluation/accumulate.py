"""Greedy centre-distance matching and precision/recall accumulation for one class.

The definitions are nuScenes' (``nuscenes.eval.detection.algo.accumulate``), reproduced
exactly and vectorised: predictions are taken by descending score (ties: later first), each
takes the closest still-unmatched ground truth of its frame if that is nearer than the
threshold (xy distance, strict ``<``). Recall is sampled at 101 points; the TP errors
(translation, scale, orientation) are cumulative means over matches, resampled on the same
confidence grid. The result is the devkit's own ``DetectionMetricData``, so its ``calc_ap``
and ``calc_tp`` apply unchanged. A test checks agreement with the devkit's ``accumulate``.

Shapes: P predictions, G ground-truth boxes, S frames; all of one class.
"""
from typing import Dict, Union

import numba
import numpy as np
from nuscenes.eval.common.utils import cummean
from nuscenes.eval.detection.data_classes import DetectionMetricData

__all__ = ['accumulate_class', 'yaw_abs_diff', 'scale_error']


@numba.njit(cache=True)
def _greedy_match(pred_frame, pred_xy, gt_start, gt_xy, dist_th):
    """Match predictions (already in processing order) to ground truth.

    Args:
        pred_frame: (P,) int frame index of each prediction.
        pred_xy: (P, 2) prediction centres.
        gt_start: (S + 1,) the ground truth of frame s is ``gt_xy[gt_start[s]:gt_start[s+1]]``.
        gt_xy: (G, 2) ground-truth centres.
        dist_th: match threshold in metres.

    Returns:
        (P,) index into gt_xy of the matched box, -1 for false positives.
    """
    taken = np.zeros(gt_xy.shape[0], dtype=np.bool_)
    out = np.full(pred_xy.shape[0], -1, dtype=np.int64)
    for i in range(pred_xy.shape[0]):
        s = pred_frame[i]
        best = np.inf
        best_j = -1
        for j in range(gt_start[s], gt_start[s + 1]):
            if taken[j]:
                continue
            dx = pred_xy[i, 0] - gt_xy[j, 0]
            dy = pred_xy[i, 1] - gt_xy[j, 1]
            d = np.sqrt(dx * dx + dy * dy)
            if d < best:
                best = d
                best_j = j
        if best_j >= 0 and best < dist_th:
            taken[best_j] = True
            out[i] = best_j
    return out


def yaw_abs_diff(yaw_gt: Union[np.ndarray, float], yaw_pred: Union[np.ndarray, float],
                 period: float = 2 * np.pi) -> np.ndarray:
    """|smallest angle from yaw_pred to yaw_gt|, in [0, pi] (nuScenes ``yaw_diff``)."""
    diff = (yaw_gt - yaw_pred + period / 2) % period - period / 2
    diff = np.where(diff > np.pi, diff - 2 * np.pi, diff)
    return np.abs(diff)


def scale_error(size_gt: np.ndarray, size_pred: np.ndarray) -> np.ndarray:
    """1 - IoU of two boxes aligned at the same centre and heading; sizes (M, 3)."""
    inter = np.prod(np.minimum(size_gt, size_pred), axis=1)
    union = np.prod(size_gt, axis=1) + np.prod(size_pred, axis=1) - inter
    return 1.0 - inter / union


def accumulate_class(gt: Dict[str, np.ndarray], pred: Dict[str, np.ndarray],
                     dist_th: float) -> DetectionMetricData:
    """Precision, recall and TP errors of one class at one distance threshold.

    Args:
        gt (dict): ground truth of the class: ``frame`` (G,) int frame index, ``xy`` (G, 2),
            ``size`` (G, 3), ``yaw`` (G,), in frame order then original order.
        pred (dict): predictions of the class: ``frame`` (P,), ``xy`` (P, 2), ``size``
            (P, 3), ``yaw`` (P,), ``score`` (P,), in original order (frame order, then
            box order), which decides ties exactly as the devkit does.
        dist_th (float): centre-distance threshold in metres.

    Returns:
        DetectionMetricData: 101-point recall, precision, confidence, and the errors
        ``trans_err``, ``scale_err``, ``orient_err`` (velocity and attribute errors are
        not evaluated here: NaN).
    """
    npos = len(gt['frame'])
    if npos == 0 or len(pred['frame']) == 0:
        return DetectionMetricData.no_predictions()
    num_frames = int(max(gt['frame'].max(), pred['frame'].max())) + 1
    gt_start = np.zeros(num_frames + 1, dtype=np.int64)
    np.add.at(gt_start, gt['frame'] + 1, 1)
    gt_start = np.cumsum(gt_start)
    if np.any(np.diff(gt['frame']) < 0):
        raise ValueError('ground truth must be grouped by frame, in frame order')

    idx = np.arange(len(pred['score']))
    order = np.lexsort((-idx, -pred['score']))  # score descending, ties: later first
    match = _greedy_match(pred['frame'][order].astype(np.int64),
                          np.ascontiguousarray(pred['xy'][order], dtype=np.float64),
                          gt_start, np.ascontiguousarray(gt['xy'], dtype=np.float64),
                          float(dist_th))
    is_tp = match >= 0
    if not is_tp.any():
        return DetectionMetricData.no_predictions()
    conf = pred['score'][order]
    tp = np.cumsum(is_tp).astype(float)
    fp = np.cumsum(~is_tp).astype(float)
    prec = tp / (fp + tp)
    rec = tp / float(npos)

    rec_interp = np.linspace(0, 1, DetectionMetricData.nelem)
    prec = np.interp(rec_interp, rec, prec, right=0)
    conf_interp = np.interp(rec_interp, rec, conf, right=0)

    p_sel = order[is_tp]
    g_sel = match[is_tp]
    match_conf = conf[is_tp]
    errors = dict(
        trans_err=np.linalg.norm(pred['xy'][p_sel] - gt['xy'][g_sel], axis=1),
        scale_err=scale_error(gt['size'][g_sel], pred['size'][p_sel]),
        orient_err=yaw_abs_diff(gt['yaw'][g_sel], pred['yaw'][p_sel]))
    for key, values in errors.items():
        tmp = cummean(values)
        errors[key] = np.interp(conf_interp[::-1], match_conf[::-1], tmp[::-1])[::-1]
    nan = np.full(DetectionMetricData.nelem, np.nan)
    return DetectionMetricData(recall=rec_interp, precision=prec, confidence=conf_interp,
                               vel_err=nan, attr_err=nan, **errors)
