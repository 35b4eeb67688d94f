"""Box conventions: the one place where boxes change layout or frame.

- Devkit annotations (Lyft / nuScenes / Ithaca365 tables): ``translation`` the box's
  centre (the gravity centre), ``size`` = (w, l, h), a rotation quaternion.
- mmdet3d LiDAR boxes (z-up frames: LiDAR, ego, global): ``[x, y, z, l, w, h, yaw, ...]``,
  (x, y, z) the BOTTOM centre (``LiDARInstance3DBoxes``, origin (0.5, 0.5, 0)), yaw the
  heading of the length axis, counter-clockwise about z from +x. The info files keep
  these.
- mmdet3d camera boxes: ``[x, y, z, l, h, w, ry, ...]`` in the camera frame (x right,
  y down, z forward), bottom centre (``CameraInstance3DBoxes``); ``cam_instances`` of the
  info files and the monocular heads use them.

Shapes: N boxes, D >= 7 box dims.
"""
from typing import Optional, Sequence, Tuple, Union

import numpy as np
import torch
from mmdet3d.structures import Box3DMode, CameraInstance3DBoxes, LiDARInstance3DBoxes
from numpy.typing import ArrayLike

__all__ = ['enough_lidar_points', 'transform_lidar_boxes', 'annotation_to_box', 'box_to_annotation',
           'lidar_boxes_to_camera', 'camera_boxes_to_lidar']


def annotation_to_box(translation: Sequence[float], size_wlh: Sequence[float],
                      yaw: float) -> list:
    """A devkit annotation (centre, (w, l, h), heading) as an mmdet3d LiDAR-layout box
    ``[x, y, z_bottom, l, w, h, yaw]`` in the annotation's frame: the bottom is h/2 below
    the centre along that frame's z (``transform_lidar_boxes`` keeps the centre exact
    through tilted frames)."""
    w, l, h = (float(v) for v in size_wlh)
    x, y, z = (float(v) for v in translation)
    return [x, y, z - h / 2, l, w, h, float(yaw)]


def box_to_annotation(bottom: Sequence[float], size_lwh: Sequence[float],
                      rotation: Optional[ArrayLike] = None) -> Tuple[list, list]:
    """(centre, (w, l, h)) of a box given by its bottom centre and (l, w, h): the centre is
    h/2 above the bottom along the box's own up axis (``rotation[:, 2]``; the frame's z
    when no (3, 3) ``rotation`` is given), so a tilted box keeps its true centre."""
    l, w, h = (float(v) for v in size_lwh)
    up = np.array([0.0, 0.0, 1.0]) if rotation is None else np.asarray(rotation)[:, 2]
    centre = np.asarray(bottom, dtype=np.float64) + up * (h / 2)
    return [float(v) for v in centre], [w, l, h]


def lidar_boxes_to_camera(boxes: Union[np.ndarray, LiDARInstance3DBoxes],
                          lidar2cam: ArrayLike) -> CameraInstance3DBoxes:
    """LiDAR-layout boxes (array (N, >=7) or LiDARInstance3DBoxes) in a camera's frame.

    ``correct_yaw``: mmdet3d otherwise ignores the rotation of ``lidar2cam`` for the yaw
    (``ry = -yaw - pi/2`` holds only for the default LiDAR-to-camera axes)."""
    if not isinstance(boxes, LiDARInstance3DBoxes):
        boxes = LiDARInstance3DBoxes(torch.as_tensor(np.asarray(boxes)[:, :7],
                                                     dtype=torch.float32))
    rt = torch.as_tensor(np.asarray(lidar2cam), dtype=boxes.tensor.dtype)
    return boxes.convert_to(Box3DMode.CAM, rt_mat=rt, correct_yaw=True)


def camera_boxes_to_lidar(boxes_cam: CameraInstance3DBoxes,
                          cam2lidar: ArrayLike) -> LiDARInstance3DBoxes:
    """Camera-frame boxes in a z-up frame (LiDAR or ego: ``cam2lidar`` is cam-to-that),
    7 dims (extra dims such as velocity are dropped); ``correct_yaw`` as above."""
    rt = torch.as_tensor(np.asarray(cam2lidar), dtype=boxes_cam.tensor.dtype,
                         device=boxes_cam.tensor.device)
    seven = boxes_cam.__class__(boxes_cam.tensor[:, :7], box_dim=7)
    return seven.convert_to(Box3DMode.LIDAR, rt_mat=rt, correct_yaw=True)


def transform_lidar_boxes(boxes: np.ndarray, src2dst: np.ndarray,
                          length_axes: Optional[np.ndarray] = None) -> np.ndarray:
    """Express boxes given in frame ``src`` in frame ``dst``.

    The gravity centre (the annotated centre: the bottom centre + h/2 along src's z) is
    transformed as a point, and the returned bottom centre is h/2 below it along dst's z,
    so the box keeps its centre in every frame even when the frames differ by pitch or
    roll (mmdet3d's converters do the same: LiDAR boxes from annotated centres with
    origin (0.5, 0.5, 0.5)). The yaw becomes the heading of the transformed length axis,
    projected onto the dst ground plane (for a box rotation Rz(yaw) Ry(pitch) Rx(roll),
    exactly its yaw). Sizes are unchanged.

    Args:
        boxes (np.ndarray): (N, D) boxes in ``src``, D >= 7.
        src2dst (np.ndarray): (4, 4) transform ``p_dst = src2dst @ p_src``.
        length_axes (np.ndarray, optional): (N, 3) the boxes' length axes in ``src``
            (a tilted box's ``R[:, 0]``); default the horizontal ``(cos yaw, sin yaw,
            0)``. The returned yaw is the heading of the transformed axis.

    Returns:
        np.ndarray: (N, D) boxes in ``dst`` (a new array; the input is not modified).
    """
    boxes = np.asarray(boxes, dtype=np.float64)
    if boxes.ndim != 2 or boxes.shape[1] < 7:
        raise ValueError(f'boxes must be (N, >=7), got shape {boxes.shape}')
    rt = np.asarray(src2dst, dtype=np.float64)
    if rt.shape != (4, 4):
        raise ValueError(f'src2dst must be (4, 4), got shape {rt.shape}')
    out = boxes.copy()
    centre = boxes[:, :3].copy()
    centre[:, 2] += boxes[:, 5] / 2
    out[:, :3] = centre @ rt[:3, :3].T + rt[:3, 3]
    out[:, 2] -= boxes[:, 5] / 2
    if length_axes is None:
        heading = np.stack([np.cos(boxes[:, 6]), np.sin(boxes[:, 6]), np.zeros(len(boxes))],
                           1)
    else:
        heading = np.asarray(length_axes, dtype=np.float64).reshape(len(boxes), 3)
    heading = heading @ rt[:3, :3].T
    out[:, 6] = np.arctan2(heading[:, 1], heading[:, 0])
    return out


def enough_lidar_points(num_pts: ArrayLike, min_pts: int) -> np.ndarray:
    """Which boxes count, by their LiDAR point count: ``num_pts >= min_pts``, and an unknown
    count (negative) always counts. The one rule of the evaluation's ground truth (the
    nuScenes devkit's ``filter_eval_boxes``) and of the datasets' ``min_lidar_pts``.

    Args:
        num_pts (array-like): (N,) point counts, -1 where unknown.
        min_pts (int): The fewest points a box needs.

    Returns:
        np.ndarray: (N,) bool.
    """
    num_pts = np.asarray(num_pts, dtype=np.int64).reshape(-1)
    return (num_pts >= min_pts) | (num_pts < 0)
