"""Fill the traversal store with the past frames an index refers to (resumable)."""
import multiprocessing as mp
import os
import signal
from typing import Sequence, Tuple

import numpy as np
from tqdm import tqdm

from ..lidar_io import load_lidar_bin
from .store import verify_frame, write_frame

__all__ = ['build_store']


def _encode_one(job):
    token, path, num_cols, lidar2global, store_dir, step, on_truncated = job
    points = load_lidar_bin(path, num_cols, on_truncated)
    return token, write_frame(store_dir, token, points, lidar2global, step)


def _die_with_parent(parent: int) -> None:
    """Pool initializer: the worker is killed when the process that started it dies
    (Linux ``prctl(PR_SET_PDEATHSIG, SIGKILL)``), so no worker goes on writing into the
    store of a killed build. Elsewhere nothing is set (a worker then ends when it next
    talks to its dead parent)."""
    try:
        import ctypes
        libc = ctypes.CDLL(None, use_errno=True)
        if libc.prctl(1, int(signal.SIGKILL), 0, 0, 0) != 0:        # PR_SET_PDEATHSIG
            return
    except (OSError, AttributeError):
        return
    if os.getppid() != parent:                # the parent died before prctl took effect
        os._exit(1)


def build_store(jobs: Sequence[Tuple[str, str, np.ndarray]], store_dir: str, num_cols: int,
                step: float = 0.01, workers: int = 1, on_truncated: str = 'pad',
                progress: bool = True) -> dict:
    """Encode past frames into ``store_dir``; complete, verified files are skipped.

    Args:
        jobs (list[tuple[str, str, np.ndarray]]): (token, .bin path, lidar2global (4, 4)).
        store_dir (str): The store.
        num_cols (int): Floats per point in the .bin files.
        step (float): Quantisation step (m).
        workers (int): Processes.
        on_truncated (str): Policy for truncated .bin files (see load_lidar_bin).
        progress (bool): Progress bar.

    Returns:
        dict: ``written``, ``skipped`` (already complete), ``bytes`` written,
        ``points_dropped`` (beyond the int16 range).
    """
    todo = [(t, p, num_cols, m, store_dir, step, on_truncated) for t, p, m in jobs
            if not verify_frame(store_dir, t)]
    stats = dict(written=0, skipped=len(jobs) - len(todo), bytes=0, points_dropped=0)
    bar = tqdm(total=len(jobs), initial=stats['skipped'], unit='frame', disable=not progress,
               desc='traversal store')
    pool = None
    if workers > 1 and len(todo) > 1:
        pool = mp.get_context('fork').Pool(workers, initializer=_die_with_parent,
                                           initargs=(os.getpid(), ))
        results = pool.imap_unordered(_encode_one, todo, chunksize=8)
    else:
        results = map(_encode_one, todo)
    try:
        for _, (nbytes, dropped) in results:
            stats['written'] += 1
            stats['bytes'] += nbytes
            stats['points_dropped'] += dropped
            bar.update(1)
    finally:
        if pool is not None:
            pool.terminate()
        bar.close()
    return stats
