"""Re-evaluate frame dumps with another min_gt_points.

Ground truth with fewer LiDAR points than ``min_gt_points`` is left out (the evaluation's
default, 1, leaves out the boxes without a point; 0 evaluates every annotated box).

Example::

    python -m projects.synthtown_study.synthtown_study.analysis.reevaluate 0 \\
        baseline=base.pkl asyncdepth=ad.pkl
"""
import argparse
from typing import List, Optional, Sequence

from asyncdepth_plugin.evaluation import evaluate_detections

from .frames import add_dumps_argument, load_frames

__all__ = ['reevaluate', 'summary_cells', 'main']

RANGES = ('0-30', '30-50', '0-50')


def reevaluate(frames: dict, min_gt_points: int) -> dict:
    """The paper's metric (``evaluate_detections``, without curves) on a frame dump."""
    return evaluate_detections(frames['gts'], frames['preds'], frames['classes'],
                               min_gt_points=min_gt_points, with_curves=False)


def summary_cells(res: dict, classes: Sequence[str]) -> List[str]:
    """The printed summary of a result: mAP 0-50, AP and ground-truth count per class and
    range, the TP errors and DS of the main range."""
    cells = [f"mAP {res['mAP']['0-50'] * 100:.1f}"]
    for c in classes:
        cells += [f"{c} {rg} {res['mAP_class'][rg][c] * 100:.1f} (n={res['num_gt'][rg][c]})"
                  for rg in RANGES]
    m = res['main']
    cells.append(f"ATE {m['ATE']:.3f} ASE {m['ASE']:.3f} AOE {m['AOE']:.3f} DS {m['DS']:.3f}")
    return cells


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('min_gt_points', type=int,
                        help='ground truth with fewer LiDAR points is not evaluated')
    add_dumps_argument(parser)
    args = parser.parse_args(argv)
    for label, path in args.dumps:
        frames = load_frames(path)
        res = reevaluate(frames, args.min_gt_points)
        print(f'min_gt_points={args.min_gt_points} {label}: '
              + ', '.join(summary_cells(res, frames['classes'])))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
