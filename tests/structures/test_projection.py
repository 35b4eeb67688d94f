"""The projection: one convention, checked by hand-placed points through both
augmentations, and the multi-view renderer built on it."""
import numpy as np
import pytest
import torch
from mmdet3d.registry import TRANSFORMS
from mmdet3d.utils import register_all_modules

import asyncdepth_plugin  # noqa: F401
from asyncdepth_plugin.datasets.transforms.image_aug import sample_image_aug
from asyncdepth_plugin.ops import render_depth
from asyncdepth_plugin.structures import (
    as_matrix4,
    compose_lidar2img,
    image_extent,
    lidar_aug_matrix,
    multiview_lidar2img,
    project_to_image,
)

register_all_modules(init_default_scope=True)

# a camera looking along LiDAR +x, and one looking along +y (left)
LIDAR2CAM_FRONT = np.array([[0.0, -1, 0, 0], [0, 0, -1, 0], [1, 0, 0, 0], [0, 0, 0, 1]])
LIDAR2CAM_LEFT = np.array([[1.0, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]])
K = np.array([[50.0, 0, 32], [0, 50, 24], [0, 0, 1]])


def bev_aug_matrix(m3):
    """A (3, 3) pixel map as BEVFusion's img_aug_matrix (on [u, v, d, 1])."""
    m = np.eye(4)
    m[:2, :2], m[:2, 3] = m3[:2, :2], m3[:2, 2]
    return m


def test_a_hand_placed_point_lands_on_the_predicted_pixel_after_both_augmentations():
    p = np.array([10.0, 1.0, 0.5, 1.0])                # LiDAR frame, 10 m ahead
    rng = np.random.default_rng(0)
    m3, _ = sample_image_aug((48, 64), (40, 56), (0.8, 1.2), (0.0, 0.1), (-5, 5), True,
                             True, rng)
    img_aug = bev_aug_matrix(m3)
    aug = lidar_aug_matrix(rotation=0.3, scale=1.05, flip_y=True, translation=[0.5, -1, 0])
    # by hand: the camera sees the un-augmented point; the pixel is then warped by m3
    q = K @ (LIDAR2CAM_FRONT @ p)[:3]
    uv = m3 @ np.array([q[0] / q[2], q[1] / q[2], 1.0])
    m = compose_lidar2img(K, LIDAR2CAM_FRONT, img_aug, aug)
    r = m @ (aug @ p)                                   # the augmented point
    np.testing.assert_allclose(r[:2] / r[2], uv[:2], atol=1e-9)
    np.testing.assert_allclose(r[2], q[2], atol=1e-9)  # depth unchanged by the image aug
    # and back: the frustum point (u d, v d, d) is the augmented point
    back = np.linalg.inv(m) @ np.array([uv[0] * q[2], uv[1] * q[2], q[2], 1.0])
    np.testing.assert_allclose(back, aug @ p, atol=1e-9)


def test_project_to_image_and_extent():
    uv, z = project_to_image(np.array([[1.0, 0.5, 10.0], [0, 0, 5]]), K)
    np.testing.assert_allclose(uv, [[37, 26.5], [32, 24]])
    np.testing.assert_allclose(z, [10, 5])
    corners = np.array([[x, y, 10.0] for x in (-100, 1) for y in (-1, 2) for _ in (0, 1)])
    x0, y0, x1, y1 = image_extent(corners, K, (48, 64))
    assert (x0, x1) == (0, 37) and (y0, y1) == (19, 34)      # clipped on the left
    np.testing.assert_allclose(as_matrix4(K)[:3, :3], K)


def _wall(axis, dist=8.0, n=41):
    a, b = np.meshgrid(np.linspace(-1, 1, n), np.linspace(-1, 1, n))
    pts = np.zeros((a.size, 3), np.float32)
    pts[:, axis], pts[:, 1 - axis], pts[:, 2] = dist, a.ravel(), b.ravel()
    return pts


def test_multi_view_renderer_equals_one_render_per_camera_with_its_own_matrices():
    rng = np.random.default_rng(1)
    augs = [bev_aug_matrix(sample_image_aug((48, 64), (40, 56), (0.8, 1.2), (0, 0.1),
                                            (-5, 5), True, True, rng)[0]) for _ in range(2)]
    clouds = [np.concatenate([_wall(0), _wall(1)]), _wall(1, 12.0)]
    scene = lidar_aug_matrix(rotation=0.2, scale=0.95, flip_y=True)
    moved = [(p @ scene[:3, :3].T + scene[:3, 3]).astype(np.float32) for p in clouds]
    results = dict(past_points=moved, past_mask=np.array([True, True]),
                   lidar2cam=[LIDAR2CAM_FRONT, LIDAR2CAM_LEFT], cam2img=[K, K],
                   ori_cam2img=[K, K], img_aug_matrix=augs, lidar_aug_matrix=scene,
                   img_shape=(40, 56))
    out = TRANSFORMS.build(dict(type='AsyncDepthRenderer'))(results)
    depth = out['past_depth']
    assert depth.shape == (2, 2, 40, 56) and out['past_mask'].tolist() == [True, True]
    for cam, l2c in enumerate([LIDAR2CAM_FRONT, LIDAR2CAM_LEFT]):
        # the un-augmented clouds through that camera alone give the same maps
        ref = compose_lidar2img(K, l2c, augs[cam])
        for t, p in enumerate(clouds):
            want = render_depth(torch.from_numpy(p), torch.tensor(ref[None],
                                                                   dtype=torch.float32),
                                (40, 56))[0]
            # float32 rounding of the moved points may move a point across a pixel edge
            assert (depth[cam, t] != want).float().mean() < 0.01
            assert bool((want > 0).sum() > 50) == ((cam, t) != (0, 1))
    # the front camera sees the x wall only at 8 m, the left one the y walls
    assert depth[0, 1].max() < 0 and torch.allclose(depth[1, 1][depth[1, 1] > 0],
                                                   torch.tensor(12.0), atol=0.3)


def test_multi_view_renderer_and_view_transform_read_the_intrinsics_alike():
    """One policy (structures.multiview_lidar2img) for the renderer and the Lift-Splat
    view transform: without img_aug_matrix an edited cam2img is used as it is; with it
    as well, the two records are refused, naming the sample."""
    from asyncdepth_plugin.models import batch_lidar2img
    k2 = K.copy()
    k2[0, 0] *= 2
    results = dict(past_points=[_wall(0)], past_mask=np.array([True]),
                   lidar2cam=[LIDAR2CAM_FRONT], cam2img=[k2], ori_cam2img=[K],
                   img_shape=(48, 64), sample_idx=7)
    renderer = TRANSFORMS.build(dict(type='AsyncDepthRenderer'))
    depth = renderer(dict(results))['past_depth']
    want = render_depth(torch.from_numpy(_wall(0)),
                        torch.tensor(compose_lidar2img(k2, LIDAR2CAM_FRONT)[None],
                                     dtype=torch.float32), (48, 64))[0]
    assert (want > 0).sum() > 50 and torch.equal(depth[0, 0], want)
    np.testing.assert_allclose(batch_lidar2img([results])[0].numpy(),
                               multiview_lidar2img(results), rtol=1e-6)
    both = dict(results, img_aug_matrix=[np.eye(4)])
    for fn in (renderer, lambda r: batch_lidar2img([r])):
        with pytest.raises(ValueError, match='sample 7: cam2img was edited in place'):
            fn(dict(both))
    with pytest.raises(ValueError, match='sample 7: 2 lidar2cam but 1 cam2img'):
        multiview_lidar2img(dict(results, lidar2cam=[LIDAR2CAM_FRONT] * 2))
