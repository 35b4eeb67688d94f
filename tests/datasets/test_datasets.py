"""LyftResplitDataset / Ithaca365Dataset: multi-view and monocular, past traversals reach
the pipeline, and in test mode no sample is ever replaced."""
import os.path as osp

import mmengine
import numpy as np
import pytest
from mmdet3d.registry import DATASETS
from mmdet3d.structures import CameraInstance3DBoxes, LiDARInstance3DBoxes
from mmengine.registry import init_default_scope


def build(kind, raw_root, out, split, load_type, test_mode=True, **kw):
    name = 'lyft' if kind == 'LyftResplitDataset' else 'ithaca365'
    data_root = osp.join(raw_root, 'v1.01-train') if name == 'lyft' else raw_root
    return DATASETS.build(dict(type=kind, data_root=data_root,
                               ann_file=osp.join(out, f'{name}_infos_{split}.pkl'),
                               load_type=load_type, test_mode=test_mode, **{'pipeline': [], **kw}))


@pytest.mark.parametrize('kind', ['LyftResplitDataset', 'Ithaca365Dataset'])
def test_frame_based_samples_carry_past_traversals(kind, prepared_lyft, prepared_ithaca):
    raw, out, _ = prepared_lyft if kind == 'LyftResplitDataset' else prepared_ithaca
    ds = build(kind, raw, out, 'test', 'frame_based')
    infos = mmengine.load(ds.ann_file)['data_list']
    assert len(ds) == len(infos)
    s = ds[0]
    assert s['past_traversals'] == infos[0]['past_traversals']
    assert osp.isdir(s['traversal_store'])
    assert osp.isfile(s['lidar_points']['lidar_path'])
    assert all(osp.isfile(img['img_path']) for img in s['images'].values())
    np.testing.assert_allclose(s['lidar2global'], np.asarray(infos[0]['ego2global']) @
                               np.asarray(infos[0]['lidar_points']['lidar2ego']))
    assert isinstance(s['eval_ann_info']['gt_bboxes_3d'], LiDARInstance3DBoxes)
    assert ds.metainfo['classes'] == (('car', 'truck', 'bus', 'bicycle', 'pedestrian')
                                      if kind == 'LyftResplitDataset' else ('car', 'pedestrian'))


def test_monocular_samples_one_per_camera(prepared_lyft):
    raw, out, _ = prepared_lyft
    ds = build('LyftResplitDataset', raw, out, 'train', 'mv_image_based', test_mode=False,
               filter_empty_gt=False)
    infos = mmengine.load(ds.ann_file)['data_list']
    assert len(ds) == 6 * len(infos)
    cams = [ds.get_data_info(i)['cam_name'] for i in range(6)]
    assert len(set(cams)) == 6
    frame = infos[0]
    for i in range(6):
        s = ds.get_data_info(i)
        assert s['sample_idx'] == frame['sample_idx']          # the metric merges by it
        assert s['token'] == frame['token']                    # and matches by this
        assert list(s['images']) == [s['cam_name']]
        assert s['past_traversals'] == frame['past_traversals']
        ann = s['ann_info']
        assert isinstance(ann['gt_bboxes_3d'], CameraInstance3DBoxes)
        assert len(ann['gt_bboxes_3d']) == len(frame['cam_instances'][s['cam_name']])
        assert ann['centers_2d'].shape == (len(ann['gt_bboxes_3d']), 2)
    assert sum(len(ds.get_data_info(i)['ann_info']['gt_labels_3d']) for i in range(60)) > 0


def test_the_frame_token_is_packed_for_the_metric(prepared_lyft):
    raw, out, _ = prepared_lyft
    init_default_scope('mmdet3d')
    ds = build('LyftResplitDataset', raw, out, 'test', 'mv_image_based',
               pipeline=[dict(type='LoadImageFromFileMono3D'),
                         dict(type='PackAsyncDepthInputs', keys=['img'])])
    frame = mmengine.load(ds.ann_file)['data_list'][0]
    assert ds[0]['data_samples'].metainfo['token'] == frame['token']


def test_test_mode_never_replaces_a_sample(prepared_lyft):
    raw, out, _ = prepared_lyft
    ds = build('LyftResplitDataset', raw, out, 'test', 'frame_based', filter_empty_gt=True)
    infos = mmengine.load(ds.ann_file)['data_list']
    tokens = [ds[i]['token'] for i in range(len(ds))]
    assert tokens == [f['token'] for f in infos]


def test_bad_load_type_is_refused(prepared_lyft):
    raw, out, _ = prepared_lyft
    with pytest.raises(ValueError, match='load_type'):
        build('LyftResplitDataset', raw, out, 'test', 'per_camera')
