"""Cross-range score ranking of car predictions.

Per dump: the car AP (mean over the matching thresholds) at 0-30 / 30-50 / 0-50 m; the
0-50 m AP when the scores of the predictions at 30-50 m are multiplied by alpha (alpha 1:
as evaluated); and, matching at 2 m in the 0-50 m pool, the precision of the near and the
far predictions among the top scores.

Example::

    python -m projects.synthtown_study.synthtown_study.analysis.score_ranking \\
        baseline=base.pkl asyncdepth=ad.pkl
"""
import argparse
from typing import Dict, List, Optional, Sequence

import numpy as np
from nuscenes.eval.detection.algo import calc_ap

from asyncdepth_plugin.evaluation import (
    FrameBoxes,
    accumulate_class,
    class_arrays,
    frame_offsets,
    greedy_match,
)

from .frames import add_dumps_argument, load_frames, preds_by_frame

__all__ = ['ALPHAS', 'class_ap', 'damped_far_ap', 'ranking_stats', 'format_report', 'main']

ALPHAS = (0.25, 0.5, 0.75, 1.0, 1.5, 2.0)
DIST_THS = (0.5, 1.0, 2.0, 4.0)


def class_ap(gts: Sequence[FrameBoxes], preds: Sequence[FrameBoxes], cls: int,
             lo: float, hi: float, far_alpha: float = 1.0, far_from: float = 30.0) -> float:
    """AP (in %) of one class in the range [lo, hi), mean over the matching thresholds,
    with the scores of the predictions at ``far_from`` m or more multiplied by
    ``far_alpha``.

    Args:
        gts (Sequence[FrameBoxes]): Ground truth of the frames.
        preds (Sequence[FrameBoxes]): Predictions, each frame's token one of ``gts``'.
        cls (int): Class index.
        lo (float): Range lower bound (ego xy distance, inclusive).
        hi (float): Range upper bound, exclusive.
        far_alpha (float): Factor on the far predictions' scores.
        far_from (float): Where "far" begins.
    """
    g = class_arrays(gts, cls, lo, hi, is_gt=True)
    p = class_arrays(preds_by_frame(gts, preds), cls, lo, hi, is_gt=False)
    far = np.linalg.norm(p['xy'], axis=1) >= far_from
    p['score'] = np.where(far, p['score'] * far_alpha, p['score'])
    return float(np.mean([calc_ap(accumulate_class(g, p, th), 0.1, 0.1)
                          for th in DIST_THS]) * 100)


def damped_far_ap(gts: Sequence[FrameBoxes], preds: Sequence[FrameBoxes], cls: int,
                  alphas: Sequence[float] = ALPHAS) -> Dict[float, float]:
    """The 0-50 m AP of :func:`class_ap` for each factor on the 30-50 m scores."""
    return {a: class_ap(gts, preds, cls, 0.0, 50.0, far_alpha=a) for a in alphas}


def _mean(x: np.ndarray) -> float:
    return float(x.mean()) if len(x) else float('nan')


def ranking_stats(gts: Sequence[FrameBoxes], preds: Sequence[FrameBoxes], cls: int,
                  dist_th: float = 2.0, far_from: float = 30.0) -> dict:
    """How near and far predictions of one class rank in the 0-50 m pool.

    The predictions are matched at ``dist_th`` by descending score (ties: the earlier
    first).

    Returns:
        dict: ``num_gt``, ``num_gt_far``, ``num_pred``, ``num_pred_far``; ``top`` a list,
        for k = G/4, G/2, G (G the ground-truth count), of dicts ``k``, ``far_share``,
        ``precision_near``, ``precision_far`` among the k best-scored predictions and
        ``score_at_k``; and ``scores`` {'near', 'far': dict of ``median``, ``p90``,
        ``p99`` of the scores, ``tp_median`` of the true positives' scores and
        ``fp_p90`` of the false positives'} (NaN where there is none).
    """
    g = class_arrays(gts, cls, 0.0, 50.0, is_gt=True)
    p = class_arrays(preds_by_frame(gts, preds), cls, 0.0, 50.0, is_gt=False)
    order = np.argsort(-p['score'], kind='stable')
    score, xy = p['score'][order], p['xy'][order]
    num_frames = int(max(g['frame'].max(initial=0), p['frame'].max(initial=0))) + 1
    match = greedy_match(p['frame'][order].astype(np.int64),
                         np.ascontiguousarray(xy, dtype=np.float64),
                         frame_offsets(g['frame'], num_frames),
                         np.ascontiguousarray(g['xy'], dtype=np.float64), float(dist_th))
    tp = match >= 0
    far = np.linalg.norm(xy, axis=1) >= far_from
    ngt = len(g['frame'])
    out = dict(num_gt=ngt, num_gt_far=int((np.linalg.norm(g['xy'], axis=1) >= far_from).sum()),
               num_pred=len(order), num_pred_far=int(far.sum()), top=[], scores={})
    for k in (ngt // 4, ngt // 2, ngt):
        top = slice(0, k)
        out['top'].append(dict(
            k=k, far_share=_mean(far[top]), precision_near=_mean(tp[top][~far[top]]),
            precision_far=_mean(tp[top][far[top]]),
            score_at_k=float(score[k - 1]) if 0 < k <= len(score) else float('nan')))
    for name, sel in (('near', ~far), ('far', far)):
        sc, t = score[sel], tp[sel]
        q = np.quantile(sc, [0.5, 0.9, 0.99]) if len(sc) else np.full(3, np.nan)
        out['scores'][name] = dict(
            median=float(q[0]), p90=float(q[1]), p99=float(q[2]),
            tp_median=float(np.median(sc[t])) if t.any() else float('nan'),
            fp_p90=float(np.quantile(sc[~t], 0.9)) if (~t).any() else float('nan'))
    return out


def format_report(label: str, ap: Dict[str, float], damped: Dict[float, float],
                  stats: dict) -> List[str]:
    """The printed lines of one dump."""
    lines = [f"{label}: car AP 0-30 {ap['0-30']:.1f}, 30-50 {ap['30-50']:.1f}, "
             f"0-50 {ap['0-50']:.1f}",
             '  0-50 with far scores x alpha: '
             + ', '.join(f'{a}: {v:.1f}' for a, v in damped.items()),
             f"  {stats['num_gt']} cars ({stats['num_gt_far']} far), {stats['num_pred']} "
             f"predictions ({stats['num_pred_far']} far)"]
    for t in stats['top']:
        lines.append(f"  top {t['k']}: far share {t['far_share']:.2f}, precision near "
                     f"{t['precision_near']:.2f} far {t['precision_far']:.2f}, score at k "
                     f"{t['score_at_k']:.3f}")
    for name, s in stats['scores'].items():
        lines.append(f"  {name} preds: score median {s['median']:.3f} p90 {s['p90']:.3f} "
                     f"p99 {s['p99']:.3f}; TP score median {s['tp_median']:.3f}, "
                     f"FP score p90 {s['fp_p90']:.3f}")
    return lines


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_dumps_argument(parser)
    args = parser.parse_args(argv)
    for label, path in args.dumps:
        frames = load_frames(path)
        gts, preds = frames['gts'], frames['preds']
        c = list(frames['classes']).index('car')
        ap = {f'{lo:g}-{hi:g}': class_ap(gts, preds, c, lo, hi)
              for lo, hi in ((0.0, 30.0), (30.0, 50.0), (0.0, 50.0))}
        lines = format_report(label, ap, damped_far_ap(gts, preds, c),
                              ranking_stats(gts, preds, c))
        print('\n'.join(lines))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
