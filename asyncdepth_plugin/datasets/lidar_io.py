"""Reading raw LiDAR ``.bin`` files (float32, C columns), with a policy for bad sizes.

One real Lyft file is truncated: its size is not a multiple of 5 floats. The documented
fix is to pad the last point with zeros (``'pad'``, the default) or drop it (``'trim'``);
``'error'`` refuses such a file. Either way a warning names the file.
"""
import os.path as osp
import warnings

import numpy as np

__all__ = ['load_lidar_bin', 'TruncatedLidarFileWarning']


class TruncatedLidarFileWarning(UserWarning):
    pass


def load_lidar_bin(path: str, num_cols: int, on_truncated: str = 'pad') -> np.ndarray:
    """Points (P, num_cols) float32 from a ``.bin`` file.

    Args:
        path (str): The file.
        num_cols (int): Floats per point (Lyft 5, Ithaca365 4).
        on_truncated (str): 'pad', 'trim' or 'error' for a size that is not a multiple
            of ``num_cols`` floats.

    Raises:
        FileNotFoundError: naming the file.
        ValueError: for a truncated file with ``on_truncated='error'``, naming it.
    """
    if on_truncated not in ('pad', 'trim', 'error'):
        raise ValueError(f"on_truncated must be 'pad', 'trim' or 'error', got {on_truncated!r}")
    if not osp.isfile(path):
        raise FileNotFoundError(f'LiDAR file {path!r} not found')
    raw = np.fromfile(path, dtype=np.float32)
    extra = raw.size % num_cols
    if extra:
        msg = (f'LiDAR file {path!r} is truncated: {raw.size} floats is not a multiple of '
               f'{num_cols}')
        if on_truncated == 'error':
            raise ValueError(msg + ' (to read it anyway: tools/create_data.py --on-truncated '
                             "pad or trim; in Python, on_truncated='pad' or 'trim')")
        warnings.warn(f'{msg}; {"zero-padding" if on_truncated == "pad" else "dropping"} '
                      'the last point', TruncatedLidarFileWarning, stacklevel=2)
        if on_truncated == 'pad':
            raw = np.concatenate([raw, np.zeros(num_cols - extra, np.float32)])
        else:
            raw = raw[:raw.size - extra]
    return raw.reshape(-1, num_cols)
