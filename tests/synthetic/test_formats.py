"""The generated trees load with the real SDKs / our reader, and their token chains hold."""
import os
import os.path as osp
import re

import numpy as np
import pytest
from lyft_dataset_sdk.lyftdataset import LyftDataset
from nuscenes.nuscenes import NuScenes

from asyncdepth_plugin.datasets import Ithaca365Tables

LYFT_CAMS = {'CAM_FRONT', 'CAM_FRONT_RIGHT', 'CAM_BACK_RIGHT', 'CAM_BACK', 'CAM_BACK_LEFT',
             'CAM_FRONT_LEFT'}


@pytest.fixture(scope='module')
def lyft(synthtown_lyft):
    root = osp.join(synthtown_lyft[0], 'v1.01-train')
    return LyftDataset(data_path=root, json_path=osp.join(root, 'v1.01-train'), verbose=False)


def _check_chain(rows, get, first=None, last=None):
    assert rows[0]['prev'] == '' and rows[-1]['next'] == ''
    for a, b in zip(rows, rows[1:]):
        assert a['next'] == b['token'] and b['prev'] == a['token']
    if first is not None:
        assert rows[0]['token'] == first and rows[-1]['token'] == last


def test_lyft_sdk_and_nuscenes_devkit_load_the_tree(lyft, synthtown_lyft):
    out, summary = synthtown_lyft
    assert len(lyft.scene) == summary['scenes'] == 8
    assert len(lyft.sample) == summary['frames']
    nusc = NuScenes(version='v1.01-train', dataroot=osp.join(out, 'v1.01-train'), verbose=False)
    assert len(nusc.sample) == len(lyft.sample)
    sample = lyft.sample[len(lyft.sample) // 2]
    assert set(sample['data']) == LYFT_CAMS | {'LIDAR_TOP'}
    lidar_path, boxes, _ = lyft.get_sample_data(sample['data']['LIDAR_TOP'])
    raw = np.fromfile(lidar_path, dtype=np.float32)
    assert raw.size % 5 == 0 and raw.size > 0
    cam = lyft.get('sample_data', sample['data']['CAM_FRONT'])
    assert cam['width'] != 1920 and cam['width'] / cam['height'] == pytest.approx(1224 / 1024,
                                                                                 rel=0.03)
    # the LiDAR is mounted yawed 180 degrees, as in real Lyft
    lidar_sd = lyft.get('sample_data', sample['data']['LIDAR_TOP'])
    calib = lyft.get('calibrated_sensor', lidar_sd['calibrated_sensor_token'])
    w, x, y, z = calib['rotation']
    assert abs(z) == pytest.approx(1.0, abs=1e-6)
    # split files for mmdet3d's converter, one region each
    train = open(osp.join(out, 'train.txt')).read().split()
    val = open(osp.join(out, 'val.txt')).read().split()
    assert train and val and not set(train) & set(val)
    assert set(train) | set(val) == {s['name'] for s in lyft.scene}


def test_lyft_token_chains(lyft):
    for scene in lyft.scene:
        samples = [s for s in lyft.sample if s['scene_token'] == scene['token']]
        samples.sort(key=lambda s: s['timestamp'])
        _check_chain(samples, lyft.get, scene['first_sample_token'], scene['last_sample_token'])
        assert scene['nbr_samples'] == len(samples)
        for channel in LYFT_CAMS | {'LIDAR_TOP'}:
            sds = [lyft.get('sample_data', s['data'][channel]) for s in samples]
            _check_chain(sds, lyft.get)
            assert all(sd['ego_pose_token'] for sd in sds)
    for inst in lyft.instance:
        anns = [lyft.get('sample_annotation', inst['first_annotation_token'])]
        while anns[-1]['next']:
            anns.append(lyft.get('sample_annotation', anns[-1]['next']))
        assert anns[-1]['token'] == inst['last_annotation_token']
        assert len(anns) == inst['nbr_annotations']
        assert all(a['instance_token'] == inst['token'] for a in anns)
    logs = {log['token'] for log in lyft.log}
    assert set(lyft.map[0]['log_tokens']) == logs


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
        _check_chain(samples, t.get, scene['first_sample_token'], scene['last_sample_token'])
        locs = [t.lidar_of(s)['location_token'] for s in samples]
        assert len(set(locs)) == len(locs)      # at most one frame per drive per place
    # places are shared across drives
    shared = [loc['token'] for loc in t.locations if len(t.lidar_frames_at(loc['token'])) == 4]
    assert len(shared) > 0.8 * len(t.sample) / 4
    assert {a['category_name'] for a in t.sample_annotation} <= {
        'car', 'truck', 'bus', 'pedestrian', 'bicyclist'}
    assert all(isinstance(a['attribute_tokens'], str) for a in t.sample_annotation)


def test_ithaca_reader_names_missing_or_broken_tables(tmp_path, synthtown_ithaca):
    with pytest.raises(FileNotFoundError, match='v1.1'):
        Ithaca365Tables(str(tmp_path))
    os.makedirs(tmp_path / 'v1.1')
    with pytest.raises(FileNotFoundError, match='attribute.json'):
        Ithaca365Tables(str(tmp_path))
    src = osp.join(synthtown_ithaca[0], 'v1.1')
    for f in os.listdir(src):
        (tmp_path / 'v1.1' / f).write_bytes(open(osp.join(src, f), 'rb').read())
    (tmp_path / 'v1.1' / 'scene.json').write_text('{not json')
    with pytest.raises(ValueError, match='scene.json'):
        Ithaca365Tables(str(tmp_path))
