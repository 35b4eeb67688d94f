"""The traversal store: past LiDAR frames on disk, compact, each stored once.

A past frame is kept in its own LiDAR frame, with its ``lidar2global`` pose, so one file
serves every sample that uses it. Coordinates are quantised to ``step`` metres (default
1 cm: every coordinate within 5 mm, so a depth map moves by at most 8.7 mm), stored per
axis as int16, delta-coded along the scan order, zigzag-mapped and byte-shuffled, then
zlib-compressed. Intensity and ring are not kept: depth maps need only xyz.

File layout (little endian): magic ``b'ADTS'``, version u8, 3 pad bytes, count u32,
step f32, crc32 u32 of the payload, lidar2global 16 x f64, payload.

Shapes: P points.
"""
import os
import os.path as osp
import struct
import zlib

import numpy as np

from ...utils import atomic_write

__all__ = ['encode_frame', 'decode_frame', 'write_frame', 'read_frame', 'verify_frame',
           'frame_path', 'StoreError']

MAGIC, VERSION = b'ADTS', 1
_HEADER = struct.Struct('<4sB3xIfI16d')
_LIMIT = 32767


class StoreError(ValueError):
    """A store file is missing, truncated or corrupt (the message names it)."""


def _zigzag(d):
    return ((d << 1) ^ (d >> 31)).astype(np.uint32)


def _unzigzag(z):
    z = z.astype(np.int64)
    return (z >> 1) ^ -(z & 1)


def encode_frame(points, lidar2global, step=0.01, level=6):
    """Encode one frame.

    Args:
        points (np.ndarray): (P, >=3) points in the frame's own LiDAR frame.
        lidar2global (np.ndarray): (4, 4) pose of that LiDAR.
        step (float): Quantisation step in metres.
        level (int): zlib level.

    Returns:
        tuple[bytes, int]: the file content, and the number of points dropped for lying
        beyond the int16 range (|coordinate| > 32767 * step).
    """
    xyz = np.asarray(points, dtype=np.float64)[:, :3]
    q = np.round(xyz / step)
    keep = np.all(np.abs(q) <= _LIMIT, axis=1)
    q = q[keep].astype(np.int32)
    deltas = np.diff(q, axis=0, prepend=np.zeros((1, 3), np.int32))
    z = _zigzag(deltas.T.ravel())                      # per axis, scan order
    # zigzagged deltas fit 17 bits; split into byte planes (low, mid, high)
    planes = np.stack([(z & 0xFF), (z >> 8) & 0xFF, (z >> 16) & 0xFF]).astype(np.uint8)
    payload = zlib.compress(planes.tobytes(), level)
    pose = np.asarray(lidar2global, dtype=np.float64).reshape(16)
    header = _HEADER.pack(MAGIC, VERSION, int(keep.sum()), float(step),
                          zlib.crc32(payload), *pose)
    return header + payload, int((~keep).sum())


def decode_frame(data, name='<bytes>'):
    """Decode a store file's content.

    Returns:
        tuple[np.ndarray, np.ndarray]: points (P, 3) float32 in the frame's LiDAR frame,
        and lidar2global (4, 4) float64.

    Raises:
        StoreError: naming ``name`` if the content is truncated or corrupt.
    """
    if len(data) < _HEADER.size:
        raise StoreError(f'store file {name} is truncated ({len(data)} bytes)')
    magic, version, count, step, crc, *pose = _HEADER.unpack_from(data)
    if magic != MAGIC or version != VERSION:
        raise StoreError(f'store file {name} is not a traversal-store file (v{VERSION})')
    payload = data[_HEADER.size:]
    if zlib.crc32(payload) != crc:
        raise StoreError(f'store file {name} is corrupt (checksum mismatch)')
    planes = np.frombuffer(zlib.decompress(payload), dtype=np.uint8).reshape(3, -1)
    z = planes[0].astype(np.uint32) | (planes[1].astype(np.uint32) << 8) | \
        (planes[2].astype(np.uint32) << 16)
    if z.size != 3 * count:
        raise StoreError(f'store file {name}: {z.size} values for {count} points')
    deltas = _unzigzag(z).reshape(3, count).T
    q = np.cumsum(deltas, axis=0)
    return (q * step).astype(np.float32), np.asarray(pose, dtype=np.float64).reshape(4, 4)


def frame_path(store_dir, token):
    """Where the frame ``token`` lives: ``store_dir/<2 hex>/<token>.bin``."""
    return osp.join(store_dir, token[:2], f'{token}.bin')


def write_frame(store_dir, token, points, lidar2global, step=0.01):
    """Encode and write one frame atomically; returns (bytes written, points dropped)."""
    data, dropped = encode_frame(points, lidar2global, step)
    atomic_write(frame_path(store_dir, token), lambda f: f.write(data))
    return len(data), dropped


def read_frame(store_dir, token):
    """Points (P, 3) in the frame's LiDAR frame and its lidar2global (4, 4)."""
    path = frame_path(store_dir, token)
    if not osp.isfile(path):
        raise StoreError(f'past frame {token} is not in the traversal store ({path})')
    with open(path, 'rb') as f:
        return decode_frame(f.read(), path)


def verify_frame(store_dir, token):
    """Whether the frame's file exists and passes its checksum (for resuming)."""
    path = frame_path(store_dir, token)
    try:
        with open(path, 'rb') as f:
            data = f.read()
        if len(data) < _HEADER.size:
            return False
        magic, version, _, _, crc, *_ = _HEADER.unpack_from(data)
        return magic == MAGIC and version == VERSION and zlib.crc32(data[_HEADER.size:]) == crc
    except OSError:
        return False


def store_size(store_dir):
    """Total bytes of the store files."""
    total = 0
    for d, _, files in os.walk(store_dir):
        total += sum(osp.getsize(osp.join(d, f)) for f in files if f.endswith('.bin'))
    return total
