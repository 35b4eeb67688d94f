"""Dumped frames: the ground truth and predictions of the evaluated test frames, as the
paper's metric builds them (``AsyncDepthDetMetric.build_frames``), with the class names.

A dump is a pickle of ``dict(gts=[FrameBoxes], preds=[FrameBoxes], classes=[str])``; the
analyses name dumps on the command line as ``LABEL=PATH``.
"""
import argparse
import pickle
from typing import List, Optional, Sequence, Tuple

from asyncdepth_plugin.evaluation import FrameBoxes

__all__ = ['save_frames', 'load_frames', 'labelled_path', 'add_dumps_argument',
           'preds_by_frame']


def save_frames(path: str, gts: Sequence[FrameBoxes], preds: Sequence[FrameBoxes],
                classes: Sequence[str]) -> None:
    """Pickle a dump to ``path``."""
    with open(path, 'wb') as f:
        pickle.dump(dict(gts=list(gts), preds=list(preds), classes=list(classes)), f)


def load_frames(path: str) -> dict:
    """A dump written by :func:`save_frames`: ``gts``, ``preds``, ``classes``.

    Raises:
        ValueError: if the file holds something else.
    """
    with open(path, 'rb') as f:
        frames = pickle.load(f)
    if not isinstance(frames, dict) or not {'gts', 'preds', 'classes'} <= set(frames):
        raise ValueError(f'{path!r} is not a frame dump (gts, preds, classes)')
    return frames


def labelled_path(value: str) -> Tuple[str, str]:
    """``LABEL=PATH`` as (label, path): the argparse type of the dump arguments."""
    label, sep, path = value.partition('=')
    if not sep or not label or not path:
        raise argparse.ArgumentTypeError(f'expected LABEL=PATH, got {value!r}')
    return label, path


def add_dumps_argument(parser: argparse.ArgumentParser) -> None:
    """The positional ``LABEL=PATH`` arguments, one or more, as ``dumps``."""
    parser.add_argument('dumps', nargs='+', type=labelled_path, metavar='LABEL=PATH',
                        help='a row label and a frame dump written by dump_frames')


def preds_by_frame(gts: Sequence[FrameBoxes], preds: Sequence[FrameBoxes]
                   ) -> List[Optional[FrameBoxes]]:
    """The predictions aligned to the ground-truth frames by token (None: no predictions)."""
    index = {g.token: i for i, g in enumerate(gts)}
    out: List[Optional[FrameBoxes]] = [None] * len(gts)
    for p in preds:
        out[index[p.token]] = p
    return out
