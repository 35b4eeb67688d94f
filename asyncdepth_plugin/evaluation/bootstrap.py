"""Paired bootstrap interval of an mAP gain over test scenes.

Two models evaluated on the same frames; the frames are grouped (by scene: frames of a
drive are not independent). One resample draws as many groups as there are, with
replacement, and both models are scored on it, each frame counted as often as its group
was drawn. The gain's interval is the percentile interval of the resampled gains.

Scoring a resample does not match boxes again: the greedy matching of the paper's metric
(:mod:`.accumulate`) pairs a prediction only with ground truth of its own frame, so each
prediction's true/false-positive flag does not depend on which other frames are counted.
A resample re-weights the predictions, already in score order, by their frame's count
and recomputes the precision-recall curve and the nuScenes AP; with every count 1 the
result is :func:`~.detection_eval.evaluate_detections`'s mAP (a test checks it).

Shapes: F frames, G groups, P predictions of one class.
"""
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from .accumulate import frame_offsets, greedy_match
from .detection_eval import class_arrays
from .frame_boxes import FrameBoxes

__all__ = ['paired_bootstrap_gain', 'matched_flags', 'weighted_map']

_RECALL = np.linspace(0.0, 1.0, 101)


def _aligned(gts: Sequence[FrameBoxes], preds: Sequence[FrameBoxes]
             ) -> List[Optional[FrameBoxes]]:
    index = {g.token: i for i, g in enumerate(gts)}
    out: List[Optional[FrameBoxes]] = [None] * len(gts)
    for p in preds:
        if p.token not in index:
            raise ValueError(f'prediction for frame {p.token!r}, which has no ground truth')
        out[index[p.token]] = p
    return out


def matched_flags(gts: Sequence[FrameBoxes], preds: Sequence[FrameBoxes], num_classes: int,
                  dist_ths: Sequence[float], lo: float, hi: float, min_gt_points: int = 1
                  ) -> Dict[Tuple[int, float], dict]:
    """Per (class, threshold): the predictions in the metric's processing order with their
    frame and true-positive flag, and the ground-truth count of every frame.

    Returns:
        dict: ``(class, threshold) -> dict(frame (P,) int64, tp (P,) bool, npos (F,)
        int64)``.
    """
    aligned = _aligned(gts, preds)
    out = {}
    for c in range(num_classes):
        gt = class_arrays(gts, c, lo, hi, is_gt=True, min_gt_points=min_gt_points)
        pr = class_arrays(aligned, c, lo, hi, is_gt=False)
        npos = np.bincount(gt['frame'], minlength=len(gts)).astype(np.int64)
        idx = np.arange(len(pr['score']))
        order = np.lexsort((-idx, -pr['score']))      # as accumulate_class
        frame = pr['frame'][order].astype(np.int64)
        start = frame_offsets(gt['frame'], len(gts))
        pred_xy = np.ascontiguousarray(pr['xy'][order], np.float64)
        gt_xy = np.ascontiguousarray(gt['xy'], np.float64)
        for th in dist_ths:
            if len(gt['frame']) == 0 or len(frame) == 0:
                tp = np.zeros(len(frame), dtype=bool)
            else:
                tp = greedy_match(frame, pred_xy, start, gt_xy, float(th)) >= 0
            out[(c, float(th))] = dict(frame=frame, tp=tp, npos=npos)
    return out


def _ap(flags: dict, weights: np.ndarray, min_recall: float, min_precision: float) -> float:
    """nuScenes AP of one class and threshold with frame ``weights`` (F,) int."""
    npos = float(np.dot(flags['npos'], weights))
    if npos == 0 or len(flags['tp']) == 0:
        return 0.0
    rep = weights[flags['frame']]
    tp_seq = np.repeat(flags['tp'], rep)        # a frame drawn k times: its boxes k times
    if not tp_seq.any():
        return 0.0
    tp = np.cumsum(tp_seq, dtype=np.float64)
    prec = tp / np.arange(1, len(tp_seq) + 1, dtype=np.float64)
    prec = np.interp(_RECALL, tp / npos, prec, right=0)
    prec = prec[round(100 * min_recall) + 1:] - min_precision
    prec[prec < 0] = 0
    return float(np.mean(prec)) / (1.0 - min_precision)


def weighted_map(flags: Dict[Tuple[int, float], dict], weights: np.ndarray,
                 num_classes: int, dist_ths: Sequence[float], min_recall: float = 0.1,
                 min_precision: float = 0.1) -> float:
    """mAP (mean over classes of the mean AP over thresholds; a class without ground
    truth scores 0, the metric's ``empty_class='zero'``) with frame ``weights``."""
    per_class = [np.mean([_ap(flags[(c, float(th))], weights, min_recall, min_precision)
                          for th in dist_ths]) for c in range(num_classes)]
    return float(np.mean(per_class))


def paired_bootstrap_gain(gts: Sequence[FrameBoxes], preds_base: Sequence[FrameBoxes],
                          preds_other: Sequence[FrameBoxes], class_names: Sequence[str],
                          groups: Sequence[str], num_resamples: int = 1000, seed: int = 0,
                          level: float = 0.95,
                          dist_ths: Sequence[float] = (0.5, 1.0, 2.0, 4.0),
                          lo: float = 0.0, hi: float = 50.0, min_gt_points: int = 1,
                          min_recall: float = 0.1, min_precision: float = 0.1) -> dict:
    """The mAP gain ``other - base`` with its paired bootstrap interval over groups.

    Args:
        gts (Sequence[FrameBoxes]): Ground truth of the evaluated frames (F).
        preds_base, preds_other (Sequence[FrameBoxes]): Each model's predictions on those
            frames (matched by token; frames without predictions may be left out).
        class_names (Sequence[str]): The evaluated classes.
        groups (Sequence[str]): (F,) the group (test scene) of each ground-truth frame.
        num_resamples (int): Resamples (at least 1000 for a reported interval).
        seed (int): Seed of the resampling.
        level (float): Coverage of the interval. Defaults to 0.95.
        dist_ths, lo, hi, min_gt_points, min_recall, min_precision: As the metric (the
            range bucket [lo, hi) of the headline mAP).

    Returns:
        dict: ``gain`` (AP points, x100), ``low`` / ``high`` (the interval), ``base`` /
        ``other`` (mAP x100 on all frames), ``num_groups``, ``num_resamples``, ``seed``,
        ``level``.

    Raises:
        ValueError: if ``groups`` does not have one entry per frame, or with fewer than
            two groups.
    """
    if len(groups) != len(gts):
        raise ValueError(f'{len(groups)} group labels for {len(gts)} frames')
    if not 0 < level < 1:
        raise ValueError(f'level must be in (0, 1), got {level}')
    names, group_of = np.unique(np.asarray(groups, dtype=str), return_inverse=True)
    if len(names) < 2:
        raise ValueError(f'a bootstrap over groups needs at least 2 groups, got {len(names)}')
    ncls = len(class_names)
    flags = [matched_flags(gts, p, ncls, dist_ths, lo, hi, min_gt_points)
             for p in (preds_base, preds_other)]
    ones = np.ones(len(gts), dtype=np.int64)
    base, other = (100 * weighted_map(f, ones, ncls, dist_ths, min_recall, min_precision)
                   for f in flags)
    rng = np.random.default_rng(seed)
    gains = np.empty(int(num_resamples))
    for i in range(int(num_resamples)):
        counts = np.bincount(rng.integers(len(names), size=len(names)), minlength=len(names))
        w = counts[group_of]
        a, b = (weighted_map(f, w, ncls, dist_ths, min_recall, min_precision) for f in flags)
        gains[i] = 100 * (b - a)
    tail = (1 - level) / 2
    low, high = np.quantile(gains, [tail, 1 - tail]) if len(gains) else (np.nan, np.nan)
    return dict(gain=other - base, low=float(low), high=float(high), base=base,
                other=other, num_groups=int(len(names)), num_resamples=int(num_resamples),
                seed=int(seed), level=float(level))
