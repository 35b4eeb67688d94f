"""The traversal store's file format: round trip, a checksum over the whole file, the
decoded-frame cache."""
import os.path as osp
import struct

import numpy as np
import pytest

from asyncdepth_plugin.datasets.traversals import store
from asyncdepth_plugin.datasets.traversals.store import (
    FrameCache,
    StoreError,
    decode_frame,
    encode_frame,
    frame_path,
    read_frame,
    verify_frame,
    write_frame,
)

TOKEN = 'ab' + 'c' * 30


def frame(seed=0, n=500):
    rng = np.random.default_rng(seed)
    pts = np.cumsum(rng.normal(0, 0.3, (n, 3)), 0).astype(np.float32)
    pose = np.eye(4)
    pose[:3, 3] = rng.uniform(-500, 500, 3)
    return pts, pose


def test_round_trip_within_half_a_step():
    pts, pose = frame()
    data, dropped = encode_frame(pts, pose, step=0.01)
    out, out_pose = decode_frame(data)
    assert dropped == 0 and out.shape == pts.shape
    assert np.abs(out - pts).max() <= 0.005 + 1e-5
    np.testing.assert_array_equal(out_pose, pose)


def test_every_flipped_bit_of_the_header_is_caught(tmp_path):
    pts, pose = frame()
    write_frame(str(tmp_path), TOKEN, pts, pose)
    path = frame_path(str(tmp_path), TOKEN)
    good = open(path, 'rb').read()
    assert verify_frame(str(tmp_path), TOKEN)
    # every header byte: magic, version, count, step, crc, pose; and a payload byte
    for at in list(range(store._HEADER.size)) + [len(good) - 1]:
        bad = bytearray(good)
        bad[at] ^= 0x10
        with pytest.raises(StoreError, match=osp.basename(path)):
            decode_frame(bytes(bad), path)
        open(path, 'wb').write(bytes(bad))
        assert not verify_frame(str(tmp_path), TOKEN), at
    open(path, 'wb').write(good)
    assert verify_frame(str(tmp_path), TOKEN)


def test_a_pose_bit_flip_that_moved_points_by_metres_no_longer_loads():
    pts, pose = frame()
    data = bytearray(encode_frame(pts, pose)[0])
    # the x translation of lidar2global is the 4th f64 of the pose (row-major)
    at = 20 + 3 * 8
    x = struct.unpack_from('<d', data, at)[0]
    struct.pack_into('<d', data, at, x + 2.0)
    with pytest.raises(StoreError, match='checksum'):
        decode_frame(bytes(data), 'f.bin')


def test_an_old_version_file_is_refused_with_the_fix():
    data = bytearray(encode_frame(*frame())[0])
    data[4] = 1
    with pytest.raises(StoreError, match='version 1.*create_data'):
        decode_frame(bytes(data), 'old.bin')


def test_cache_hits_are_read_only_and_the_budget_evicts_the_oldest(tmp_path):
    root = str(tmp_path)
    toks = [f'{i:02x}' + 'd' * 30 for i in range(4)]
    for i, t in enumerate(toks):
        write_frame(root, t, *frame(i, n=1000))         # 12 kB of float32 points each
    cache = FrameCache(max_mb=30e3 / 2**20)             # room for two frames
    a, pose = cache.read(root, toks[0])
    np.testing.assert_array_equal(a, read_frame(root, toks[0])[0])
    assert cache.read(root, toks[0])[0] is a and (cache.hits, cache.misses) == (1, 1)
    with pytest.raises(ValueError, match='read-only'):
        a[0, 0] = 1.0
    with pytest.raises(ValueError, match='read-only'):
        pose[0, 3] = 1.0
    cache.read(root, toks[1])
    cache.read(root, toks[0])                           # toks[1] is now the oldest
    cache.read(root, toks[2])
    assert [k[1] for k in cache._frames] == [toks[0], toks[2]]
    assert cache.nbytes == 2 * a.nbytes
    none = FrameCache(0)
    assert none.read(root, toks[3])[0].flags.writeable and not none._frames
    with pytest.raises(ValueError, match='max_mb'):
        FrameCache(-1)
