"""Box conventions: devkit annotations, LiDAR and camera boxes, and frames that differ by
yaw, pitch and roll."""
import numpy as np
import pytest
import torch
from conftest import rot_z
from mmdet3d.structures import LiDARInstance3DBoxes

from asyncdepth_plugin.structures import (
    annotation_to_box,
    box_to_annotation,
    camera_boxes_to_lidar,
    lidar_boxes_to_camera,
    transform_lidar_boxes,
)

# a camera looking along LiDAR +x
LIDAR2CAM_FRONT = np.array([[0.0, -1, 0, 0], [0, 0, -1, 0], [1, 0, 0, 0], [0, 0, 0, 1]])


def test_transform_lidar_boxes_round_trip_and_yaw():
    boxes = np.array([[5.0, 2.0, -1.0, 4.0, 2.0, 1.5, 0.3]])
    lidar2ego = np.eye(4)
    lidar2ego[:3, :3] = rot_z(np.pi)  # Lyft LIDAR_TOP is yawed 180 degrees from ego
    lidar2ego[:3, 3] = [1.0, 0.0, 1.8]
    ego = transform_lidar_boxes(boxes, lidar2ego)
    np.testing.assert_allclose(ego[0, :3], [-4.0, -2.0, 0.8], atol=1e-9)
    assert np.isclose(np.cos(ego[0, 6] - (0.3 + np.pi)), 1.0)
    back = transform_lidar_boxes(ego, np.linalg.inv(lidar2ego))
    np.testing.assert_allclose(back[:, :6], boxes[:, :6], atol=1e-9)
    assert np.isclose(np.cos(back[0, 6] - 0.3), 1.0)
    assert boxes[0, 0] == 5.0  # input untouched
    with pytest.raises(ValueError, match='shape'):
        transform_lidar_boxes(np.zeros((2, 5)), lidar2ego)


def test_a_tilted_frame_keeps_the_annotated_centre():
    """A LiDAR tilted 3 degrees against the ground (as the real LIDAR_TOP): the box's
    gravity centre moves as a point; the bottom is h/2 below it along the new z."""
    from pyquaternion import Quaternion
    tilt = Quaternion(axis=[1.0, 0.3, 0.0], degrees=3.0).rotation_matrix
    lidar2global = np.eye(4)
    lidar2global[:3, :3] = tilt @ rot_z(2.0)
    lidar2global[:3, 3] = [100.0, -40.0, 2.0]
    centre_g = np.array([130.0, -35.0, 1.2])
    box_g = np.array([[*centre_g[:2], centre_g[2] - 0.75, 4.0, 2.0, 1.5, 0.4]])
    box_l = transform_lidar_boxes(box_g, np.linalg.inv(lidar2global))
    centre_l = np.linalg.inv(lidar2global) @ np.append(centre_g, 1.0)
    gravity = LiDARInstance3DBoxes(torch.tensor(box_l)).gravity_center.numpy()[0]
    np.testing.assert_allclose(gravity, centre_l[:3], atol=1e-6)
    # back to global: the same box
    np.testing.assert_allclose(transform_lidar_boxes(box_l, lidar2global)[0, :6],
                               box_g[0, :6], atol=1e-9)


def test_box_conventions_round_trip():
    box = annotation_to_box([10.0, -2.0, 1.0], [2.0, 4.5, 1.6], 0.4)   # size (w, l, h)
    np.testing.assert_allclose(box, [10.0, -2.0, 0.2, 4.5, 2.0, 1.6, 0.4])  # bottom, (l, w, h)
    centre, size = box_to_annotation(box[:3], box[3:6])
    np.testing.assert_allclose(centre, [10.0, -2.0, 1.0])
    assert size == [2.0, 4.5, 1.6]
    # a camera yawed 30 degrees: camera boxes and back keep centre, size and heading
    yaw = np.deg2rad(30)
    rz = np.array([[np.cos(yaw), -np.sin(yaw), 0, 0], [np.sin(yaw), np.cos(yaw), 0, 0],
                   [0, 0, 1, 0], [0, 0, 0, 1]])
    lidar2cam = LIDAR2CAM_FRONT @ rz.T
    cam = lidar_boxes_to_camera(np.array([box]), lidar2cam)
    assert cam.tensor.shape == (1, 7)
    np.testing.assert_allclose(cam.tensor[0, 3:6].numpy(), [4.5, 1.6, 2.0], rtol=1e-6)
    back = camera_boxes_to_lidar(cam, np.linalg.inv(lidar2cam))
    np.testing.assert_allclose(back.tensor[0].numpy(), box, atol=1e-5)
