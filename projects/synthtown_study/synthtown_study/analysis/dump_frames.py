"""Dump a checkpoint's detections and ground truth on the test frames, for the analyses.

The checkpoint runs on every STRIDE-th test frame; the ground truth and predictions of the
evaluated frames, as the metric builds them, are pickled (a frame dump, :mod:`.frames`).

Example, from the repository root (the options are the training run's ``--cfg-options``)::

    python -m projects.synthtown_study.synthtown_study.analysis.dump_frames \\
        OUT/train/fcos3d/CONFIG.py OUT/train/fcos3d/iter_6000.pth 1 base.pkl \\
        data_root=OUT/data/ "classes=[car,pedestrian]"
"""
import argparse
from typing import Optional, Sequence

from mmengine.config import DictAction

from asyncdepth_plugin.engine import load_config, load_model

from ..evaluate import process_test_set
from .frames import save_frames

__all__ = ['dump_frames', 'main']


def dump_frames(config: str, checkpoint: str, stride: int = 1,
                cfg_options: Optional[dict] = None, device: Optional[str] = None,
                progress: bool = True) -> dict:
    """The ground truth and predictions of a checkpoint on the config's test set.

    Args:
        config (str): Config file of the model.
        checkpoint (str): Checkpoint to load (strictly).
        stride (int): Every ``stride``-th test frame, all of its cameras.
        cfg_options (dict, optional): Options merged into the config (shorthands allowed).
        device (str, optional): Where to run; defaults to the GPU when there is one.
        progress (bool): Show a progress bar.

    Returns:
        dict: ``gts`` and ``preds`` (lists of FrameBoxes in the ego frame, as the metric
        builds them) and ``classes`` (the class names of the label indices).
    """
    if stride < 1:
        raise ValueError(f'stride must be >= 1, got {stride}')
    cfg = load_config(config, cfg_options)
    model = load_model(cfg, checkpoint, device=device)
    evaluator, _ = process_test_set(model, cfg, method='dump', frame_stride=stride,
                                    progress=progress)
    metric = evaluator.metrics[0]
    gts, preds = metric.build_frames(metric.results)
    return dict(gts=gts, preds=preds, classes=list(evaluator.dataset_meta['classes']))


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('config', help='config file of the model')
    parser.add_argument('checkpoint', help='checkpoint file')
    parser.add_argument('stride', type=int, help='evaluate every STRIDE-th test frame')
    parser.add_argument('out', help='where to write the frame dump (a pickle)')
    parser.add_argument('cfg_options', nargs='*', action=DictAction, metavar='KEY=VALUE',
                        help="config options, as the run's --cfg-options")
    parser.add_argument('--device', help='cpu or cuda; defaults to cuda when available')
    args = parser.parse_intermixed_args(argv)
    frames = dump_frames(args.config, args.checkpoint, args.stride, args.cfg_options,
                         device=args.device)
    save_frames(args.out, **frames)
    print('wrote', args.out, len(frames['gts']), 'frames')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
