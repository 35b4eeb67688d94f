"""The generated Ithaca365 tree loads with our reader, its token chains hold and its places
are shared across drives."""
import os.path as osp
import re

import numpy as np
from conftest import check_token_chain

from asyncdepth_plugin.datasets import Ithaca365Tables


def test_ithaca_reader_and_layout(synthtown_ithaca):
    out, summary = synthtown_ithaca
    t = Ithaca365Tables(out)
    assert len(t.scene) == summary['scenes'] == 4
    names = [s['name'] for s in t.scene]
    assert len(set(names)) == 4 and all(re.fullmatch(r'\d\d-\d\d-\d{4}', n) for n in names)
    for name in ('locations', 'object_ann', 'weather'):
        assert osp.isfile(osp.join(out, 'v1.1', f'{name}.json'))
    accurate = []
    for s in t.sample:
        assert set(s['data']) == {'LIDAR_TOP', 'cam0', 'cam2'}
        assert s['data']['LIDAR_TOP'] == s['token']   # sample token == LiDAR sd token
        sd = t.lidar_of(s)
        assert sd['location_token'] and 'field.hgt_stdev' in sd['bestpos']     # devkit keys
        accurate.append(t.is_accurate(sd))
        raw = np.fromfile(osp.join(out, sd['filename']), dtype=np.float32)
        assert raw.size % 4 == 0 and raw.size > 0
    assert 0 < sum(accurate) < len(accurate)   # a few frames are marked inaccurate
    for scene in t.scene:
        samples = sorted((s for s in t.sample if s['scene_token'] == scene['token']),
                         key=lambda s: s['timestamp'])
        check_token_chain(samples, scene['first_sample_token'], scene['last_sample_token'])
        locs = [t.lidar_of(s)['location_token'] for s in samples]
        assert len(set(locs)) == len(locs)      # at most one frame per drive per place
    # places are shared across drives
    shared = [loc['token'] for loc in t.locations if len(t.lidar_frames_at(loc['token'])) == 4]
    assert len(shared) > 0.8 * len(t.sample) / 4
    assert {a['category_name'] for a in t.sample_annotation} <= {
        'car', 'truck', 'bus', 'pedestrian', 'bicyclist'}
    assert all(isinstance(a['attribute_tokens'], str) for a in t.sample_annotation)
