"""AsyncDepthRenderer: depth maps stay aligned with the final image under resize and flip."""
import os.path as osp

import numpy as np
import pytest
import torch
from mmdet3d.registry import DATASETS, TRANSFORMS
from mmdet3d.utils import register_all_modules

import asyncdepth_plugin  # noqa: F401

register_all_modules(init_default_scope=True)

LIDAR2CAM = np.array([[0.0, -1.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0], [1.0, 0.0, 0.0, 0.0],
                      [0.0, 0.0, 0.0, 1.0]])
K = np.array([[100.0, 0.0, 32.0], [0.0, 100.0, 24.0], [0.0, 0.0, 1.0]])


def wall(x=10.0, half=1.0, n=81):
    """A dense square wall facing the camera, x metres ahead (LiDAR frame)."""
    y, z = np.meshgrid(np.linspace(-half, half, n), np.linspace(-half, half, n))
    return np.stack([np.full(y.size, x), y.ravel(), z.ravel()], 1).astype(np.float32)


def render(**aug):
    results = dict(past_points=[wall(), np.zeros((0, 3), np.float32)],
                   past_mask=np.array([True, False]), lidar2cam=LIDAR2CAM, ori_cam2img=K,
                   cam2img=np.zeros((3, 3)), img_shape=(48, 64))  # cam2img: must not be used
    results.update(aug)
    return TRANSFORMS.build(dict(type='AsyncDepthRenderer'))(results)


def filled_box(depth):
    v, u = np.nonzero(depth.numpy() > 0)
    return u.min(), u.max(), v.min(), v.max()


def test_known_wall_lands_where_the_camera_sees_it():
    out = render()
    d = out['past_depth']
    assert d.shape == (2, 48, 64) and out['past_mask'].tolist() == [True, False]
    # u = 32 -+ 100 * 1 / 10 = 22..42 (both edges inside), rows likewise 14..34
    assert filled_box(d[0]) == (22, 42, 14, 34)
    assert torch.all(d[0][d[0] > 0] == 10.0) and torch.all(d[1] == -1)


def test_resize_and_flip_follow_the_image():
    half = render(scale_factor=np.array([0.5, 0.5]), img_shape=(24, 32))['past_depth'][0]
    assert half.shape == (24, 32) and filled_box(half) == (11, 21, 7, 17)
    flipped = render(flip=True, flip_direction='horizontal')['past_depth'][0]
    plain = render()['past_depth'][0]
    # u' = W - u: the wall spans u = 22..42, so 64 - 42 .. 64 - 22 = 22..42 again
    assert filled_box(flipped) == (22, 42, 14, 34)
    agree = (torch.fliplr(plain) > 0) == (flipped > 0)
    assert agree.float().mean() > 0.98
    both = render(scale_factor=np.array([0.5, 0.5]), img_shape=(24, 32), flip=True,
                  flip_direction='horizontal')['past_depth'][0]
    assert ((torch.fliplr(half) > 0) == (both > 0)).float().mean() > 0.97


def test_unsupported_augmentation_raises():
    with pytest.raises(NotImplementedError, match='crop'):
        render(img_crop_offset=np.array([4, 0]))


def test_through_the_stock_pipeline_flip_keeps_image_and_depth_together(prepared_lyft):
    raw, out, _ = prepared_lyft
    load = [dict(type='LoadImageFromFileMono3D'),
            dict(type='LoadAnnotations3D', with_bbox=True, with_label=True,
                 with_attr_label=True, with_bbox_3d=True, with_label_3d=True,
                 with_bbox_depth=True),
            dict(type='LoadPastTraversals', num_traversals=3)]
    render_t = [dict(type='AsyncDepthRenderer')]

    def build(extra):
        return DATASETS.build(dict(type='LyftResplitDataset',
                                   data_root=osp.join(raw, 'v1.01-train'),
                                   ann_file=osp.join(out, 'lyft_infos_train.pkl'),
                                   load_type='mv_image_based', filter_empty_gt=False,
                                   pipeline=load + extra + render_t))
    plain = build([])[0]
    flipped = build([dict(type='Resize3D', scale_factor=1.0),
                     dict(type='RandomFlip3D', flip_ratio_bev_horizontal=1.0)])[0]
    assert flipped['flip'] and np.array_equal(flipped['img'], plain['img'][:, ::-1])
    d0, d1 = plain['past_depth'], flipped['past_depth']
    assert d0.shape[1:] == plain['img'].shape[:2] and (d0 > 0).sum() > 200
    agree = ((torch.flip(d0, [2]) > 0) == (d1 > 0)).float().mean()
    assert agree > 0.97
    # the mono sample's depth maps are those of its own camera
    assert plain['past_mask'].sum() >= 2
