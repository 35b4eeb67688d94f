"""The scene and pixel augmentation matrices."""
import numpy as np
import pytest
import torch
from mmdet3d.structures import LiDARInstance3DBoxes

from asyncdepth_plugin.structures import lidar_aug_matrix, projective_pixel_map


def test_lidar_aug_order_rotate_scale_flip_translate():
    m = lidar_aug_matrix(rotation=np.pi / 2, scale=2.0, flip_x=True, translation=[1, 2, 3])
    # (1, 0, 0) -> rotate (0, 1, 0) -> scale (0, 2, 0) -> flip x (0, 2, 0) -> + t
    np.testing.assert_allclose(m @ [1, 0, 0, 1], [1, 4, 3, 1], atol=1e-12)
    m = lidar_aug_matrix(flip_x=True, flip_y=True)
    np.testing.assert_allclose(m @ [1, 2, 3, 1], [-1, -2, 3, 1])
    # a box moved by the same matrix (mmdet3d's own box ops) keeps its centre on the points
    boxes = LiDARInstance3DBoxes(torch.tensor([[5.0, 2.0, -1.0, 4, 2, 1.5, 0.3]]))
    rot = lidar_aug_matrix(rotation=0.4)
    boxes.rotate(torch.tensor(0.4))        # mmdet3d: counter-clockwise by the angle
    c = rot @ np.array([5.0, 2.0, -1.0, 1.0])
    np.testing.assert_allclose(boxes.tensor[0, :3].numpy(), c[:3], atol=1e-5)
    np.testing.assert_allclose(boxes.tensor[0, 6].item(), 0.7, atol=1e-6)


def test_projective_pixel_map_refuses_a_matrix_that_touches_depth():
    bad = np.eye(4)
    bad[2, 2] = 2.0
    with pytest.raises(ValueError, match='depth untouched'):
        projective_pixel_map(bad)
