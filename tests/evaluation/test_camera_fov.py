"""The camera field-of-view rule of the evaluation."""
import numpy as np
import torch
from conftest import cam2ego_of
from mmdet3d.structures import LiDARInstance3DBoxes

from asyncdepth_plugin.evaluation import boxes_visible_in_camera


def test_fov_rule():
    cam2img = np.array([[500.0, 0, 320], [0, 500.0, 240], [0, 0, 1]])
    ego2cam = np.linalg.inv(cam2ego_of(0.0, t=(0.0, 0.0, 0.0)))
    boxes = LiDARInstance3DBoxes(torch.tensor([
        [10.0, 0.0, -1.0, 4.0, 2.0, 1.5, 0.0],    # ahead: visible
        [-10.0, 0.0, -1.0, 4.0, 2.0, 1.5, 0.0],   # behind
        [10.0, 60.0, -1.0, 4.0, 2.0, 1.5, 0.0],   # far outside the image on the left
        [0.5, 0.0, -1.0, 4.0, 2.0, 1.5, 0.0],     # straddles the camera plane
    ]))
    vis = boxes_visible_in_camera(boxes.corners.numpy(), ego2cam, cam2img, (480, 640))
    assert vis.tolist() == [True, False, False, False]
