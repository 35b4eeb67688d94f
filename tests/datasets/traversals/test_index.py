"""The traversal index, through the converter on SynthTown tiny: every sample's past
traversals lie at the offsets, within the distance limits."""
import os.path as osp

import mmengine
import numpy as np
import pytest

from asyncdepth_plugin.datasets.traversals.store import read_frame


def infos(out, name, split):
    return mmengine.load(osp.join(out, f'{name}_infos_{split}.pkl'))


@pytest.mark.parametrize('name,offsets', [('lyft', (0, -20, 20)), ('ithaca365', (0, 10, 20))])
def test_every_sample_has_two_traversals_at_the_offsets(prepared_lyft, prepared_ithaca, name,
                                                        offsets):
    _, out, _ = prepared_lyft if name == 'lyft' else prepared_ithaca
    store = osp.join(out, 'traversal_store')
    checked = 0
    for split in ('train', 'test'):
        for f in infos(out, name, split)['data_list']:
            cur = np.asarray(f['ego2global'])[:2, 3]
            assert len(f['past_traversals']) >= 2
            for t in f['past_traversals']:
                assert t['scene'] != f['scene'] and len(t['frames']) == len(offsets)
                # poses in the store are LiDAR poses; compare ego-to-ego through lidar2ego
                l2e = np.asarray(f['lidar_points']['lidar2ego'])
                xy = [(read_frame(store, tok)[1] @ np.linalg.inv(l2e))[:2, 3]
                      for tok in t['frames']]
                assert np.linalg.norm(xy[0] - cur) <= 3.0
                for off, p in zip(offsets[1:], xy[1:]):
                    assert abs(np.linalg.norm(p - xy[0]) - abs(off)) <= 3.0
                checked += 1
    assert checked > 50
