"""Randomness of a training sample that depends only on where it stands in the sampler's
stream, so that a resumed run replays the uninterrupted one.

The random augmentations of the data pipelines draw from the global generators of the
process that loads (numpy, ``random``, torch), which mmengine seeds once per data worker;
when the run is resumed the workers start over, so the samples after the resume would
get the draws of the first samples of the run. Likewise mmengine's ``BaseDataset``
replaces a sample whose pipeline returns None (``filter_empty_gt``: no box left) by one
drawn at random from the same generator.

Here the sampler (:class:`~asyncdepth_plugin.engine.ResumableSampler`) hands out each index
as a :class:`StreamIndex`, an ``int`` that also carries ``(seed, epoch, rank, position)``;
the dataset seeds the global generators from that key around the pipeline
(:func:`sample_rngs`) and draws replacements from :func:`replacement_rng`. Both depend
only on the key, which a resume restores (seed and epoch from the checkpoint, position
from the iteration), never on how many samples the process has loaded before.
"""
import contextlib
import random
from typing import Iterator, Optional, Sequence, Tuple

import numpy as np
import torch

__all__ = ['StreamIndex', 'stream_key', 'sample_rngs', 'replacement_rng']


class StreamIndex(int):
    """A dataset index (an ``int``) that carries its place in the sampler's stream.

    Args:
        index (int): The dataset index.
        key (Sequence[int]): ``(seed, epoch, rank, position)``.
    """

    key: Tuple[int, ...]

    def __new__(cls, index: int, key: Sequence[int]) -> 'StreamIndex':
        obj = super().__new__(cls, index)
        obj.key = tuple(int(k) for k in key)
        return obj

    def __reduce__(self):
        return StreamIndex, (int(self), self.key)

    def __repr__(self) -> str:
        return f'StreamIndex({int(self)}, key={self.key})'


def stream_key(idx) -> Optional[Tuple[int, ...]]:
    """The stream key of an index from a :class:`ResumableSampler`, else None."""
    return getattr(idx, 'key', None) if isinstance(idx, StreamIndex) else None


def _seed_sequence(key: Sequence[int], *more: int) -> np.random.SeedSequence:
    # SeedSequence wants non-negative entries; a seed from sync_random_seed can be any int
    return np.random.SeedSequence([int(k) % (2**63) for k in (*key, *more)])


@contextlib.contextmanager
def sample_rngs(key: Sequence[int], attempt: int = 0) -> Iterator[None]:
    """Seed numpy's, Python's and torch's global generators from ``(key, attempt)``
    while the block runs; their previous states are restored afterwards (the loading
    process may be the training process, ``num_workers=0``)."""
    np_state, py_state, torch_state = np.random.get_state(), random.getstate(), \
        torch.random.get_rng_state()
    words = _seed_sequence(key, attempt).generate_state(4, dtype=np.uint32)
    np.random.seed(words[:2])
    random.seed(int(words[2]))
    torch.manual_seed(int(words[3]) | (int(words[2]) << 32))
    try:
        yield
    finally:
        np.random.set_state(np_state)
        random.setstate(py_state)
        torch.random.set_rng_state(torch_state)


def replacement_rng(key: Sequence[int]) -> np.random.Generator:
    """The generator that draws replacements for the sample of ``key``."""
    return np.random.default_rng(_seed_sequence(key, 2**32))
