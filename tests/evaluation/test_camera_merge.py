"""Camera boxes to the ego frame, and the per-frame merge of monocular predictions."""
import numpy as np
import pytest
import torch
from conftest import cam2ego_of
from mmdet3d.structures import Box3DMode, CameraInstance3DBoxes, LiDARInstance3DBoxes

from asyncdepth_plugin.evaluation import camera_boxes_to_ego, merge_camera_predictions


def nearest_corner_error(a, b):
    """Max over corners of a of the distance to the nearest corner of b; (8, 3) each."""
    d = np.linalg.norm(a[:, None] - b[None], axis=-1)
    return d.min(1).max()


@pytest.mark.parametrize('cam_yaw', [0.0, np.pi / 3, -2.0, np.pi])
def test_camera_boxes_to_ego_moves_every_corner(cam_yaw):
    boxes = CameraInstance3DBoxes(torch.tensor([[2.0, 1.2, 15.0, 4.2, 1.6, 1.9, 0.4],
                                                [-3.0, 1.0, 8.0, 0.8, 1.7, 0.6, -2.5]]))
    cam2ego = cam2ego_of(cam_yaw)
    ego = camera_boxes_to_ego(boxes, cam2ego)
    assert isinstance(ego, LiDARInstance3DBoxes)
    for i in range(2):
        c_cam = boxes.corners[i].numpy().astype(float)
        expected = c_cam @ cam2ego[:3, :3].T + cam2ego[:3, 3]
        assert nearest_corner_error(expected, ego.corners[i].numpy()) < 1e-4


def test_merge_removes_cross_camera_duplicates_per_class():
    car = CameraInstance3DBoxes(torch.tensor([[0.0, 1.5, 20.0, 4.0, 1.5, 1.8, 0.0]]))
    # the same car seen by a second camera yawed 30 degrees: express it in that camera
    cam_a, cam_b = cam2ego_of(0.0), cam2ego_of(np.pi / 6)
    car_in_b = car.convert_to(Box3DMode.LIDAR, rt_mat=torch.tensor(cam_a, dtype=torch.float32),
                              correct_yaw=True)
    # LiDAR-type box in ego -> camera b: back through inv(cam_b)
    ego2b = torch.tensor(np.linalg.inv(cam_b), dtype=torch.float32)
    car_b = car_in_b.convert_to(Box3DMode.CAM, rt_mat=ego2b, correct_yaw=True)
    per_camera = [
        dict(bboxes_3d=car, scores_3d=torch.tensor([0.9]), labels_3d=torch.tensor([0]),
             cam2ego=cam_a),
        dict(bboxes_3d=CameraInstance3DBoxes(torch.cat([car_b.tensor, car_b.tensor,
                                                        car_b.tensor])),
             scores_3d=torch.tensor([0.6, 0.5, 0.005]), labels_3d=torch.tensor([0, 1, 1]),
             cam2ego=cam_b),
    ]
    out = merge_camera_predictions(per_camera, num_classes=2)
    # car: the two copies overlap -> the 0.9 one stays; pedestrian-labelled copy is another
    # class -> kept; the 0.005 one is under the 0.01 score threshold.
    assert sorted(out['scores_3d'].tolist()) == pytest.approx([0.5, 0.9])
    assert sorted(out['labels_3d'].tolist()) == [0, 1]
    i = int(torch.argmax(out['scores_3d']))
    np.testing.assert_allclose(out['bboxes_3d'].gravity_center[i, :2].numpy(), [21.5, 0.0],
                               atol=1e-4)
    capped = merge_camera_predictions(per_camera, num_classes=2, max_num=1)
    assert len(capped['scores_3d']) == 1 and capped['scores_3d'][0] == pytest.approx(0.9)
    empty = merge_camera_predictions([], num_classes=2)
    assert len(empty['bboxes_3d']) == 0
