"""The evaluated frames of one test run on disk: ground truth and predictions as the metric
scored them (ego frame), each frame's test scene and number of past traversals.

What paired comparisons of two runs need (:mod:`.bootstrap`, the history buckets), without
running the models again. A plain ``.npz`` of arrays (no pickled objects), written
atomically: boxes of all frames concatenated, ``*_start`` (F + 1,) the offsets of each
frame's boxes.
"""
import io
from typing import Dict, List, Optional, Sequence

import numpy as np

from ..utils import atomic_write
from .frame_boxes import FrameBoxes

__all__ = ['save_frame_dump', 'load_frame_dump']

_FIELDS = ('centers', 'sizes', 'yaws', 'labels')


def _pack(frames: Sequence[Optional[FrameBoxes]], prefix: str, extra: str) -> Dict[str, np.ndarray]:
    frames = [f for f in frames if f is not None]
    out = {f'{prefix}_token': np.array([f.token for f in frames], dtype=str),
           f'{prefix}_start': np.cumsum([0] + [len(f) for f in frames]).astype(np.int64)}
    for name in _FIELDS + (extra,):
        parts = [getattr(f, name) for f in frames]
        if any(p is None for p in parts):
            continue
        shape = (0, 3) if name in ('centers', 'sizes') else (0,)
        out[f'{prefix}_{name}'] = np.concatenate(parts) if parts else np.zeros(shape)
    return out


def _unpack(data, prefix: str, extra: str) -> List[FrameBoxes]:
    start = data[f'{prefix}_start']
    has_extra = f'{prefix}_{extra}' in data
    frames = []
    for i, token in enumerate(data[f'{prefix}_token']):
        s = slice(int(start[i]), int(start[i + 1]))
        kw = {name: data[f'{prefix}_{name}'][s] for name in _FIELDS}
        if has_extra:
            kw[extra] = data[f'{prefix}_{extra}'][s]
        frames.append(FrameBoxes(token=str(token), **kw))
    return frames


def save_frame_dump(path: str, gts: Sequence[FrameBoxes], preds: Sequence[FrameBoxes],
                    classes: Sequence[str], scenes: Sequence[str],
                    num_past: Sequence[int]) -> None:
    """Write a frame dump to ``path`` (atomically).

    Args:
        gts (Sequence[FrameBoxes]): Ground truth of the F evaluated frames (with
            ``num_pts``).
        preds (Sequence[FrameBoxes]): Predictions (with ``scores``).
        classes (Sequence[str]): Names of the label indices.
        scenes (Sequence[str]): (F,) the test scene of each ground-truth frame.
        num_past (Sequence[int]): (F,) the past traversals each frame's info lists.
    """
    if not len(scenes) == len(num_past) == len(gts):
        raise ValueError(f'{len(gts)} frames but {len(scenes)} scenes and {len(num_past)} '
                         'traversal counts')
    arrays = dict(classes=np.array(list(classes), dtype=str),
                  scenes=np.array(list(scenes), dtype=str),
                  num_past=np.asarray(num_past, dtype=np.int64),
                  **_pack(gts, 'gt', 'num_pts'), **_pack(preds, 'pred', 'scores'))
    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)
    atomic_write(path, lambda f: f.write(buf.getvalue()))


def load_frame_dump(path: str) -> dict:
    """A dump written by :func:`save_frame_dump`.

    Returns:
        dict: ``gts``, ``preds`` (lists of FrameBoxes), ``classes``, ``scenes`` (list of
        str, one per ground-truth frame) and ``num_past`` ((F,) int64).

    Raises:
        FileNotFoundError: naming the file.
        ValueError: if the file is not a frame dump.
    """
    try:
        with np.load(path, allow_pickle=False) as data:
            data = dict(data)
    except FileNotFoundError:
        raise FileNotFoundError(f'frame dump {path!r} not found (the metric writes it with '
                                'save_frames=True)') from None
    except (ValueError, OSError) as e:
        raise ValueError(f'{path!r} is not a frame dump: {e}') from e
    need = {'classes', 'scenes', 'num_past', 'gt_token', 'gt_start', 'pred_token',
            'pred_start'}
    if not need <= set(data):
        raise ValueError(f'{path!r} is not a frame dump (missing '
                         f'{", ".join(sorted(need - set(data)))})')
    return dict(gts=_unpack(data, 'gt', 'num_pts'), preds=_unpack(data, 'pred', 'scores'),
                classes=[str(c) for c in data['classes']],
                scenes=[str(s) for s in data['scenes']], num_past=data['num_past'])
