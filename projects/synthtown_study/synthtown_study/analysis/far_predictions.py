"""What the confident far car predictions lie on.

Car predictions of score >= S at 30-50 m from the ego are sorted by what lies within 4 m
of their centre (the loosest matching threshold), taking the first that applies: an
evaluated car at 30-50 m; a car the evaluation leaves out (no LiDAR point); a car of
another range; an object of another class; nothing.

Example::

    python -m projects.synthtown_study.synthtown_study.analysis.far_predictions \\
        baseline=base.pkl asyncdepth=ad.pkl
"""
import argparse
from typing import Dict, Optional, Sequence

import numpy as np

from asyncdepth_plugin.evaluation import FrameBoxes

from .frames import add_dumps_argument, load_frames, preds_by_frame

__all__ = ['CATEGORIES', 'classify_far_predictions', 'format_line', 'main']

#: What a far prediction can lie on, in the order they are tried.
CATEGORIES = ('evaluated', 'zero_pts', 'other_range', 'other_class', 'nothing')


def _in_range(boxes: FrameBoxes, cls: int, lo: float, hi: float) -> np.ndarray:
    dist = boxes.ego_dist()
    return (boxes.labels == cls) & (dist >= lo) & (dist < hi)


def classify_far_predictions(gts: Sequence[FrameBoxes], preds: Sequence[FrameBoxes],
                             classes: Sequence[str], cls: str = 'car',
                             score_thr: float = 0.4, lo: float = 30.0, hi: float = 50.0,
                             radius: float = 4.0) -> Dict[str, int]:
    """Count the far predictions of one class by what lies near them.

    Args:
        gts (Sequence[FrameBoxes]): Ground truth of the frames (with ``num_pts``).
        preds (Sequence[FrameBoxes]): Predictions, each frame's token one of ``gts``'.
        classes (Sequence[str]): Class names of the label indices.
        cls (str): The class.
        score_thr (float): Predictions of lower score are not counted.
        lo (float): The far range's lower bound (ego xy distance, inclusive).
        hi (float): Its upper bound, exclusive.
        radius (float): How near (xy, strict) a box must be to count.

    Returns:
        dict: ``far_gt`` (ground truth of the class in range), ``far_gt_zero_pts`` (of
        those, without a LiDAR point), ``total`` (predictions counted) and one count per
        entry of :data:`CATEGORIES`, which add up to ``total``.
    """
    c = list(classes).index(cls)
    out = dict(far_gt=0, far_gt_zero_pts=0, total=0, **{k: 0 for k in CATEGORIES})
    for g in gts:
        far = _in_range(g, c, lo, hi)
        out['far_gt'] += int(far.sum())
        out['far_gt_zero_pts'] += int((far & (g.num_pts == 0)).sum())
    for g, p in zip(gts, preds_by_frame(gts, preds)):
        if p is None:
            continue
        sel = _in_range(p, c, lo, hi) & (p.scores >= score_thr)
        is_car, no_pts = g.labels == c, g.num_pts == 0
        evaluated = _in_range(g, c, lo, hi) & ~no_pts
        gxy = g.centers[:, :2] - g.ego_xy
        for xy in p.centers[sel, :2] - p.ego_xy:
            near = np.linalg.norm(gxy - xy, axis=1) < radius
            out['total'] += 1
            if (near & evaluated).any():
                out['evaluated'] += 1
            elif (near & is_car & no_pts).any():
                out['zero_pts'] += 1
            elif (near & is_car).any():
                out['other_range'] += 1
            elif near.any():
                out['other_class'] += 1
            else:
                out['nothing'] += 1
    return out


def format_line(label: str, counts: Dict[str, int], score_thr: float = 0.4) -> str:
    """The printed line of one dump: the far ground truth and the categories' shares."""
    t = counts['total']
    shares = ', '.join(f'{k} {counts[k] / max(t, 1):.1%}' for k in CATEGORIES)
    return (f"{label}: far car GT {counts['far_gt']}, of which {counts['far_gt_zero_pts']} "
            f'without a LiDAR point; {t} far car predictions >= {score_thr}: {shares}')


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_dumps_argument(parser)
    parser.add_argument('--score-thr', type=float, default=0.4,
                        help='lowest score of a counted prediction (default 0.4)')
    args = parser.parse_args(argv)
    for label, path in args.dumps:
        frames = load_frames(path)
        counts = classify_far_predictions(frames['gts'], frames['preds'], frames['classes'],
                                          score_thr=args.score_thr)
        print(format_line(label, counts, args.score_thr))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
