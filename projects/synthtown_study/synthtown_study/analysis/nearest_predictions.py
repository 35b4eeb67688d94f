"""How near the predictions come to each ground-truth box, and whether their scores rank.

For every evaluated ground-truth box of a class (at least one LiDAR point, 0-50 m from
the ego), the xy distance to the nearest prediction of the same class; the share within
each matching threshold; and the scores of the class's predictions. A class whose
predictions lie near the boxes but whose scores are flat (the 99th percentile barely
above the median) has an AP near 0 at every threshold: the metric ranks by score, and a
flat heatmap has nothing to rank.

Example::

    python -m projects.synthtown_study.synthtown_study.analysis.nearest_predictions \\
        lss=lss.pkl lss-asyncdepth=ad.pkl
"""
import argparse
from typing import Dict, Optional, Sequence

import numpy as np

from asyncdepth_plugin.evaluation import FrameBoxes

from .frames import add_dumps_argument, load_frames, preds_by_frame

__all__ = ['THRESHOLDS', 'nearest_prediction_stats', 'format_line', 'main']

#: The matching thresholds of the metric (m, centre distance in xy).
THRESHOLDS = (0.5, 1.0, 2.0, 4.0)


def nearest_prediction_stats(gts: Sequence[FrameBoxes], preds: Sequence[FrameBoxes],
                             classes: Sequence[str], cls: str,
                             max_dist: float = 50.0) -> Dict[str, float]:
    """Distances from the evaluated ground truth of ``cls`` to the nearest prediction.

    Args:
        gts (Sequence[FrameBoxes]): Ground truth of the frames (with ``num_pts``).
        preds (Sequence[FrameBoxes]): Predictions, each frame's token one of ``gts``'.
        classes (Sequence[str]): Class names of the label indices.
        cls (str): The class.
        max_dist (float): Ground truth this far from the ego (xy) or farther is left out.

    Returns:
        dict: ``gt`` (boxes counted), ``within_<t>`` (share with a prediction of the class
        closer than each threshold of :data:`THRESHOLDS`; a frame without predictions
        counts as none), ``median_dist`` (m; inf when no box has a prediction),
        ``preds`` (predictions of the class in the frames), and their scores'
        ``score_p50``, ``score_p99`` and ``score_max`` (nan without predictions).
    """
    c = list(classes).index(cls)
    dists, scores = [], []
    for g, p in zip(gts, preds_by_frame(gts, preds)):
        evaluated = (g.labels == c) & (g.num_pts > 0) & (g.ego_dist() < max_dist)
        pxy = np.zeros((0, 2)) if p is None else p.centers[p.labels == c, :2]
        if p is not None:
            scores += list(p.scores[p.labels == c])
        for xy in g.centers[evaluated, :2]:
            dists.append(np.linalg.norm(pxy - xy, axis=1).min() if len(pxy) else np.inf)
    d = np.asarray(dists, dtype=float)
    s = np.asarray(scores, dtype=float)
    out = dict(gt=len(d), preds=len(s),
               median_dist=float(np.median(d)) if len(d) else float('nan'))
    out.update({f'within_{t:g}': float((d < t).mean()) if len(d) else float('nan')
                for t in THRESHOLDS})
    for name, q in (('score_p50', 50), ('score_p99', 99), ('score_max', 100)):
        out[name] = float(np.percentile(s, q)) if len(s) else float('nan')
    return out


def format_line(label: str, cls: str, st: Dict[str, float]) -> str:
    """One printed line of :func:`nearest_prediction_stats`."""
    within = ' '.join(f'<{t:g} m {100 * st[f"within_{t:g}"]:.0f} %' for t in THRESHOLDS)
    return (f'{label} {cls}: {st["gt"]} boxes, nearest prediction median '
            f'{st["median_dist"]:.2f} m ({within}); {st["preds"]} predictions, score p50 '
            f'{st["score_p50"]:.3f} p99 {st["score_p99"]:.3f} max {st["score_max"]:.3f}')


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    add_dumps_argument(parser)
    parser.add_argument('--max-dist', type=float, default=50.0,
                        help='ground truth from the ego up to this distance (m)')
    a = parser.parse_args(argv)
    for label, path in a.dumps:
        d = load_frames(path)
        for cls in d['classes']:
            st = nearest_prediction_stats(d['gts'], d['preds'], d['classes'], cls,
                                          max_dist=a.max_dist)
            print(format_line(label, cls, st))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
