"""The traversal store and the traversal map off the local disk: read through an
``mmengine.fileio`` backend (an in-memory one registered here, under ``memfs://``), they
give exactly the traversals and points the local copies give; a missing file on the
backend is named."""
import os
import os.path as osp
from typing import Dict

import mmengine
import numpy as np
import pytest
from mmdet3d.registry import TRANSFORMS
from mmengine.fileio import register_backend
from mmengine.fileio.backends import BaseStorageBackend

from asyncdepth_plugin.datasets.traversals import MapDrive, MapError, TraversalMap
from asyncdepth_plugin.datasets.traversals.store import StoreError, read_frame, verify_frame

PREFIX = 'memfs://'


class MemoryBackend(BaseStorageBackend):
    """Files held in a dict: path (``memfs://`` prefix removed) -> bytes. Counts reads."""

    files: Dict[str, bytes] = {}
    reads = 0

    @staticmethod
    def _key(filepath) -> str:
        path = str(filepath)
        return path[len(PREFIX):] if path.startswith(PREFIX) else path

    def get(self, filepath) -> bytes:
        key = self._key(filepath)
        if key not in self.files:
            raise FileNotFoundError(f'memfs: no file {key}')
        MemoryBackend.reads += 1
        return self.files[key]

    def get_text(self, filepath, encoding: str = 'utf-8') -> str:
        return self.get(filepath).decode(encoding)

    def isfile(self, filepath) -> bool:
        return self._key(filepath) in self.files

    def isdir(self, filepath) -> bool:
        key = self._key(filepath).rstrip('/') + '/'
        return any(k.startswith(key) for k in self.files)

    def exists(self, filepath) -> bool:
        return self.isfile(filepath) or self.isdir(filepath)

    def join_path(self, filepath, *filepaths) -> str:
        return '/'.join([str(filepath).rstrip('/')] + [str(p).strip('/') for p in filepaths])


register_backend('memfs', MemoryBackend, force=True, prefixes='memfs')


def upload(local_dir: str, key: str) -> str:
    """Copy a local folder into the memory backend under ``key``; its ``memfs://`` URI."""
    for d, _, names in os.walk(local_dir):
        for name in names:
            rel = osp.relpath(osp.join(d, name), local_dir).replace(os.sep, '/')
            with open(osp.join(d, name), 'rb') as f:
                MemoryBackend.files[f'{key}/{rel}'] = f.read()
    return PREFIX + key


@pytest.fixture(scope='module')
def samples(prepared_lyft, lyft_test_dataset):
    """Test samples of SynthTown tiny with past traversals, and the store's memfs URI."""
    _, out, _ = prepared_lyft
    ds = lyft_test_dataset
    with_past = [i for i in range(len(ds)) if ds.get_data_info(i)['past_traversals']]
    assert len(with_past) >= 3
    picked = [ds[i] for i in with_past[::max(len(with_past) // 6, 1)]]
    return picked, upload(osp.join(out, 'traversal_store'), 'bucket/lyft/traversal_store')


def load(results, **kw):
    return TRANSFORMS.build(dict(type='LoadPastTraversals', **kw))(dict(results))


def test_load_past_traversals_reads_the_store_through_the_backend(samples):
    picked, uri = samples
    for sample in picked:
        local = load(sample, num_traversals=5)
        before = MemoryBackend.reads
        remote = load(dict(sample, traversal_store=uri), num_traversals=5)
        assert MemoryBackend.reads - before == len(
            {tok for t in sample['past_traversals'][:5] for tok in t['frames']})
        # backend_args select the backend for a path without the prefix (mmdet3d's
        # petrel path_mapping style); the path exists on no local disk
        by_args = load(dict(sample, traversal_store=uri[len(PREFIX):]), num_traversals=5,
                       backend_args=dict(backend='memfs'))
        assert np.array_equal(local['past_mask'], remote['past_mask'])
        assert np.array_equal(local['past_mask'], by_args['past_mask'])
        for a, b, c in zip(local['past_points'], remote['past_points'],
                           by_args['past_points']):
            assert np.array_equal(a, b) and np.array_equal(a, c)
    tok = picked[0]['past_traversals'][0]['frames'][0]
    assert verify_frame(uri, tok)
    for x, y in zip(read_frame(uri, tok), read_frame(picked[0]['traversal_store'], tok)):
        assert np.array_equal(x, y)


def test_a_store_file_missing_on_the_backend_is_named(samples):
    picked, uri = samples
    sample = dict(picked[0], traversal_store=uri)
    tok = sample['past_traversals'][0]['frames'][0]
    path = f'{uri}/{tok[:2]}/{tok}.bin'
    content = MemoryBackend.files.pop(path[len(PREFIX):])
    try:
        with pytest.raises(StoreError, match=rf'past frame {tok} is not in the traversal '
                                             rf'store \({path}\)'):
            read_frame(uri, tok)
        with pytest.raises(StoreError, match=rf'past traversal of scene .*{path}'):
            load(sample, num_traversals=5, cache_mb=0)
        assert not verify_frame(uri, tok)
    finally:
        MemoryBackend.files[path[len(PREFIX):]] = content


def test_the_map_answers_through_the_backend_as_from_the_local_disk(prepared_lyft_past,
                                                                      lyft_map):
    _, out, _ = prepared_lyft_past
    info = mmengine.load(osp.join(out, 'lyft_infos_test.pkl'))
    uri = upload(lyft_map, 'bucket/map')
    local = TraversalMap(lyft_map)
    remote = TraversalMap(uri)
    by_args = TraversalMap(uri[len(PREFIX):], backend_args=dict(backend='memfs'))
    assert remote.manifest == local.manifest == by_args.manifest
    compared = 0
    for k, f in enumerate(info['data_list'][::4]):
        args = (np.asarray(f['ego2global']), f['timestamp'], 5)
        want = local.query(*args, exclude=[f['scene']], points=k % 3 == 0)
        for tmap in (remote, by_args):
            got = tmap.query(*args, exclude=[f['scene']], points=k % 3 == 0)
            assert got.traversals == want.traversals, f['token']
            assert np.array_equal(got.mask, want.mask) and got.reason == want.reason
            assert len(got.points) == len(want.points)
            for frames_got, frames_want in zip(got.points, want.points):
                for (p, l2g), (q, m2g) in zip(frames_got, frames_want):
                    assert np.array_equal(p, q) and np.array_equal(l2g, m2g)
                    compared += 1
    assert compared > 0
    # the transform of the inferencer opens the map through the same arguments
    t = TRANSFORMS.build(dict(type='MapPastTraversals', map_dir=uri[len(PREFIX):],
                              num_traversals=2, backend_args=dict(backend='memfs')))
    assert t.map.manifest == local.manifest and 'memfs' in repr(t)


def test_map_files_missing_on_the_backend_are_named_and_appends_refused(lyft_map):
    uri = upload(lyft_map, 'bucket/map-missing')
    with pytest.raises(MapError, match=rf'{uri}/nowhere/manifest\.json not found'):
        TraversalMap(f'{uri}/nowhere')
    tmap = TraversalMap(uri)
    name, info = next(iter(tmap.manifest['drives'].items()))
    del MemoryBackend.files[f'bucket/map-missing/{info["table"]}']
    with pytest.raises(MapError, match=rf'drive table {uri}/{info["table"]} is missing'):
        tmap.drive(name)
    drive = MapDrive(name='new', tokens=['t0'], timestamps=np.zeros(1),
                     ego2global=np.eye(4)[None], lidar2global=np.eye(4)[None],
                     points=lambda i: np.zeros((1, 3)))
    with pytest.raises(MapError, match='not on the local disk'):
        tmap.append_drive(drive)
