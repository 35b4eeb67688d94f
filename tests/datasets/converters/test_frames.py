"""The frame infos of the converter: boxes in the LiDAR frame against the annotations and
the devkit, point counts, per-camera instances, and a non-finite pose named."""
import os.path as osp

import mmengine
import numpy as np
import pytest
import torch
from conftest import lyft_tables_copy
from pyquaternion import Quaternion

from asyncdepth_plugin.datasets import load_lidar_bin
from asyncdepth_plugin.datasets.converters import create_lyft
from asyncdepth_plugin.structures import transform_lidar_boxes


def infos(out, name, split):
    return mmengine.load(osp.join(out, f'{name}_infos_{split}.pkl'))


def test_a_nan_pose_names_the_table_row_and_scene(synthtown_lyft, tmp_path):
    copy, rows = lyft_tables_copy(synthtown_lyft[0], tmp_path, 'ego_pose',
                                  lambda rows: rows[7]['translation'].__setitem__(1, np.nan))
    with pytest.raises(ValueError, match=rf"ego_pose {rows[7]['token']}: non-finite.*"
                                         r'sample_data \w+, scene \S+\)'):
        create_lyft(copy, str(tmp_path / 'out'), progress=False)


def test_boxes_to_lidar_and_back_match_the_annotations(prepared_lyft, lyft_db):
    _, out, _ = prepared_lyft
    n = 0
    for f in infos(out, 'lyft', 'test')['data_list'][::7]:
        l2g = np.asarray(f['ego2global']) @ np.asarray(f['lidar_points']['lidar2ego'])
        # the Lyft LiDAR is yawed ~180 degrees from ego: the conversion must handle it
        assert np.asarray(f['lidar_points']['lidar2ego'])[0, 0] < -0.99
        for inst in f['instances']:
            g = transform_lidar_boxes(np.array([inst['bbox_3d']]), l2g)[0]
            a = lyft_db.get('sample_annotation', inst['ann_token'])
            np.testing.assert_allclose(g[:2], a['translation'][:2], atol=1e-6)
            # the annotated centre itself, through the tilted LiDAR of a graded road
            assert g[2] + a['size'][2] / 2 == pytest.approx(a['translation'][2], abs=1e-6)
            np.testing.assert_allclose(g[3:6], [a['size'][1], a['size'][0], a['size'][2]])
            yaw = Quaternion(a['rotation']).yaw_pitch_roll[0]
            assert np.cos(g[6] - yaw) == pytest.approx(1.0, abs=1e-6)
            n += 1
    assert n > 20


def test_lidar_boxes_and_point_counts_match_the_devkit(prepared_lyft, lyft_db):
    """LiDAR-frame boxes against lyft_dataset_sdk's own (``get_sample_data``: annotated
    centre, sensor frame), and the point counts, which the Lyft tables leave at -1 as the
    real ones do, against mmcv's points_in_boxes_cpu on the keyframe sweep."""
    from mmcv.ops import points_in_boxes_cpu
    from mmdet3d.structures import LiDARInstance3DBoxes
    raw, out, _ = prepared_lyft
    frames = infos(out, 'lyft', 'train')['data_list'][::9]
    checked, with_points, tilted = 0, 0, 0
    for f in frames:
        sample = lyft_db.get('sample', f['token'])
        _, boxes, _ = lyft_db.get_sample_data(sample['data']['LIDAR_TOP'])
        by_token = {b.token: b for b in boxes}
        pts = load_lidar_bin(osp.join(raw, 'v1.01-train', f['lidar_points']['lidar_path']), 5)
        for inst in f['instances']:
            ref = by_token[inst['ann_token']]
            assert lyft_db.get('sample_annotation', inst['ann_token'])['num_lidar_pts'] == -1
            mine = LiDARInstance3DBoxes(np.array([inst['bbox_3d']]))
            np.testing.assert_allclose(mine.gravity_center.numpy()[0], ref.center, atol=1e-4)
            w, l, h = ref.wlh
            np.testing.assert_allclose(inst['bbox_3d'][3:6], [l, w, h], atol=1e-6)
            # the heading of the box's length axis in the LiDAR frame (pyquaternion's
            # yaw_pitch_roll, which mmdet3d's converter uses, decomposes Rx Ry Rz instead
            # and differs by ~2e-3 rad under the LiDAR's tilt; docs/data_preparation.md)
            rot = ref.orientation.rotation_matrix
            yaw = np.arctan2(rot[1, 0], rot[0, 0])
            tilted += rot[2, 2] < np.cos(np.deg2rad(0.5))    # the box tilted in the LiDAR
            assert abs(np.sin((inst['bbox_3d'][6] - yaw) / 2)) < 5e-4      # 1e-3 rad
            assert abs(np.sin((yaw - ref.orientation.yaw_pitch_roll[0]) / 2)) < 5e-3
            bottom = np.array([[*ref.center[:2], ref.center[2] - h / 2, l, w, h, yaw]])
            n = points_in_boxes_cpu(torch.tensor(pts[None, :, :3]),
                                    torch.tensor(bottom[None], dtype=torch.float32))
            assert inst['num_lidar_pts'] == int(n.sum())
            assert inst['num_lidar_pts_source'] == 'keyframe sweep'
            checked += 1
            with_points += inst['num_lidar_pts'] > 0
    assert checked > 20 and 0 < with_points < checked
    assert tilted > checked // 4            # SynthTown's boxes lie on graded roads


def test_cam_instances_carry_their_frame_instance_lidar_point_count(prepared_ithaca):
    raw, out, _ = prepared_ithaca
    checked, counts = 0, set()
    for frame in mmengine.load(osp.join(out, 'ithaca365_infos_train.pkl'))['data_list']:
        bottoms = np.array([i['bbox_3d'][:3] for i in frame['instances']]).reshape(-1, 3)
        for cam, insts in frame['cam_instances'].items():
            cam2lidar = np.linalg.inv(np.asarray(frame['images'][cam]['lidar2cam']))
            for inst in insts:
                b = cam2lidar[:3, :3] @ np.asarray(inst['bbox_3d'][:3]) + cam2lidar[:3, 3]
                j = int(np.argmin(np.linalg.norm(bottoms - b, axis=1)))
                assert np.linalg.norm(bottoms[j] - b) < 1e-3      # the same object
                assert inst['num_lidar_pts'] == frame['instances'][j]['num_lidar_pts']
                checked += 1
                counts.add(inst['num_lidar_pts'])
    assert checked > 20 and len(counts) > 5
