"""The generated Lyft tree loads with the Lyft SDK and the nuScenes devkit, and its token
chains hold."""
import os.path as osp

import numpy as np
import pytest
from conftest import check_token_chain
from nuscenes.nuscenes import NuScenes

LYFT_CAMS = {'CAM_FRONT', 'CAM_FRONT_RIGHT', 'CAM_BACK_RIGHT', 'CAM_BACK', 'CAM_BACK_LEFT',
             'CAM_FRONT_LEFT'}


def test_lyft_sdk_and_nuscenes_devkit_load_the_tree(lyft_db, synthtown_lyft):
    out, summary = synthtown_lyft
    assert len(lyft_db.scene) == summary['scenes'] == 8
    assert len(lyft_db.sample) == summary['frames']
    nusc = NuScenes(version='v1.01-train', dataroot=osp.join(out, 'v1.01-train'), verbose=False)
    assert len(nusc.sample) == len(lyft_db.sample)
    sample = lyft_db.sample[len(lyft_db.sample) // 2]
    assert set(sample['data']) == LYFT_CAMS | {'LIDAR_TOP'}
    lidar_path, boxes, _ = lyft_db.get_sample_data(sample['data']['LIDAR_TOP'])
    raw = np.fromfile(lidar_path, dtype=np.float32)
    assert raw.size % 5 == 0 and raw.size > 0
    cam = lyft_db.get('sample_data', sample['data']['CAM_FRONT'])
    assert cam['width'] != 1920 and cam['width'] / cam['height'] == pytest.approx(1224 / 1024,
                                                                                 rel=0.03)
    # the LiDAR is mounted yawed 180 degrees, as in real Lyft
    lidar_sd = lyft_db.get('sample_data', sample['data']['LIDAR_TOP'])
    calib = lyft_db.get('calibrated_sensor', lidar_sd['calibrated_sensor_token'])
    w, x, y, z = calib['rotation']
    assert abs(z) == pytest.approx(1.0, abs=1e-6)
    # split files for mmdet3d's converter, one region each
    train = open(osp.join(out, 'train.txt')).read().split()
    val = open(osp.join(out, 'val.txt')).read().split()
    assert train and val and not set(train) & set(val)
    assert set(train) | set(val) == {s['name'] for s in lyft_db.scene}


def test_lyft_token_chains(lyft_db):
    for scene in lyft_db.scene:
        samples = [s for s in lyft_db.sample if s['scene_token'] == scene['token']]
        samples.sort(key=lambda s: s['timestamp'])
        check_token_chain(samples, scene['first_sample_token'], scene['last_sample_token'])
        assert scene['nbr_samples'] == len(samples)
        for channel in LYFT_CAMS | {'LIDAR_TOP'}:
            sds = [lyft_db.get('sample_data', s['data'][channel]) for s in samples]
            check_token_chain(sds)
            assert all(sd['ego_pose_token'] for sd in sds)
    for inst in lyft_db.instance:
        anns = [lyft_db.get('sample_annotation', inst['first_annotation_token'])]
        while anns[-1]['next']:
            anns.append(lyft_db.get('sample_annotation', anns[-1]['next']))
        assert anns[-1]['token'] == inst['last_annotation_token']
        assert len(anns) == inst['nbr_annotations']
        assert all(a['instance_token'] == inst['token'] for a in anns)
    logs = {log['token'] for log in lyft_db.log}
    assert set(lyft_db.map[0]['log_tokens']) == logs
