"""Merge a frame's per-camera monocular predictions into one set in the ego frame.

Monocular detectors (FCOS3D) predict per image, in that camera's frame. Before a frame is
evaluated, its cameras' boxes are moved into the ego frame (x forward, y left, z up) and
de-duplicated with a class-wise rotated BEV NMS, as the authors do (their settings: IoU
0.05, score 0.01, at most 500 boxes per frame). The BEV IoU is invariant to the rigid
transform, so running it in the ego frame (theirs: the first camera's frame) gives the
same boxes.

Shapes: N_i boxes of camera i, M merged boxes, C classes.
"""
from typing import Sequence, Union

import numpy as np
import torch
from mmdet3d.models.layers import box3d_multiclass_nms
from mmdet3d.structures import CameraInstance3DBoxes, LiDARInstance3DBoxes, xywhr2xyxyr
from mmengine.config import ConfigDict
from torch import Tensor

from ..structures import camera_boxes_to_lidar

__all__ = ['camera_boxes_to_ego', 'merge_camera_predictions']


def camera_boxes_to_ego(boxes_cam: CameraInstance3DBoxes,
                        cam2ego: Union[np.ndarray, Tensor]) -> LiDARInstance3DBoxes:
    """Camera-frame boxes to ego-frame boxes.

    Args:
        boxes_cam (CameraInstance3DBoxes): N boxes ``[x, y, z, l, h, w, ry]`` in the
            camera frame (x right, y down, z forward), bottom centre.
        cam2ego (np.ndarray | Tensor): (4, 4) camera-to-ego transform.

    Returns:
        LiDARInstance3DBoxes: N boxes ``[x, y, z, l, w, h, yaw]`` in the ego frame, bottom
        centre (7 dims; extra dims such as velocity are dropped).
    """
    return camera_boxes_to_lidar(boxes_cam, cam2ego)


def merge_camera_predictions(per_camera: Sequence[dict], num_classes: int,
                             nms_thr: float = 0.05, score_thr: float = 0.01,
                             max_num: int = 500) -> dict:
    """Class-wise rotated BEV NMS over all cameras of one frame.

    Args:
        per_camera (list[dict]): one dict per camera with ``bboxes_3d``
            (CameraInstance3DBoxes, N_i), ``scores_3d`` (N_i,), ``labels_3d`` (N_i,) and
            ``cam2ego`` (4, 4).
        num_classes (int): C; labels are in [0, C).
        nms_thr (float): BEV IoU above which the lower-scored box is dropped.
        score_thr (float): boxes with a score <= this are dropped first.
        max_num (int): at most this many boxes are kept (highest scores).

    Returns:
        dict: ``bboxes_3d`` (LiDARInstance3DBoxes, M, ego frame), ``scores_3d`` (M,),
        ``labels_3d`` (M,).
    """
    boxes, scores, labels = [], [], []
    for cam in per_camera:
        if len(cam['bboxes_3d']) == 0:
            continue
        boxes.append(camera_boxes_to_ego(cam['bboxes_3d'], cam['cam2ego']).tensor)
        scores.append(torch.as_tensor(cam['scores_3d']).to(boxes[-1]))
        labels.append(torch.as_tensor(cam['labels_3d']).long().to(boxes[-1].device))
    if not boxes:
        return dict(bboxes_3d=LiDARInstance3DBoxes(torch.zeros(0, 7)),
                    scores_3d=torch.zeros(0), labels_3d=torch.zeros(0, dtype=torch.long))
    boxes, scores, labels = torch.cat(boxes), torch.cat(scores), torch.cat(labels)
    if labels.numel() and (labels.min() < 0 or labels.max() >= num_classes):
        raise ValueError(f'labels must be in [0, {num_classes}), got {labels.unique()}')
    lidar_boxes = LiDARInstance3DBoxes(boxes)
    one_hot = scores.new_zeros(len(scores), num_classes + 1)  # last column: background
    one_hot[torch.arange(len(scores)), labels] = scores
    cfg = ConfigDict(use_rotate_nms=True, nms_thr=nms_thr)
    kept, kept_scores, kept_labels = box3d_multiclass_nms(
        boxes, xywhr2xyxyr(lidar_boxes.bev), one_hot, score_thr, max_num, cfg)
    return dict(bboxes_3d=LiDARInstance3DBoxes(kept), scores_3d=kept_scores,
                labels_3d=kept_labels)
