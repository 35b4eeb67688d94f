"""One keyframe of one drive: the LiDAR sweep, the camera images and the annotations.

Frames: ``ego2global``, ``lidar2ego``, ``cam2ego`` as 4x4; LiDAR points in the LiDAR frame;
annotation boxes in the global frame (bottom centre, (l, w, h), yaw).
"""
from dataclasses import dataclass
from typing import TYPE_CHECKING, List, Sequence

import numpy as np

from .sensors import render_camera, scan_lidar

if TYPE_CHECKING:
    from .world import SynthTown, Traversal

__all__ = ['FrameData', 'simulate_frame', 'count_points_in_boxes']


@dataclass
class FrameData:
    """Everything recorded at one keyframe.

    Attributes:
        k (int): Keyframe index in the drive.
        t (float): Seconds since the drive's start.
        ego2global (np.ndarray): (4, 4).
        points (np.ndarray): (P, C) float32 LiDAR points, LiDAR frame.
        images (dict[str, np.ndarray]): camera name -> (H, W, 3) uint8 RGB.
        boxes (list[dict]): annotated objects: ``uid``, ``cls``, ``attribute``,
            ``bottom`` (3,), ``size`` (l, w, h), ``yaw`` (footprint heading),
            ``rotation`` (3, 3; vehicles and bicycles tilt with the road), ``num_pts``,
            ``static``.
    """
    k: int
    t: float
    ego2global: np.ndarray
    points: np.ndarray
    images: dict
    boxes: list


def count_points_in_boxes(points_global: np.ndarray, boxes: Sequence[dict]) -> List[int]:
    """(N,) number of points inside each box; points (P, 3) and boxes in one frame.

    A point is inside when, in the box frame (origin at the bottom centre, axes those of
    its ``rotation``, x along the length), |x| < l/2, |y| < w/2 and 0 <= z <= h (mmdet3d's
    ``points_in_boxes`` rule, in the box's own, possibly tilted, frame).
    """
    counts = []
    for b in boxes:
        local = (points_global - b['bottom']) @ np.asarray(b['rotation'])   # R^T d
        l, w, h = b['size']
        inside = ((np.abs(local[:, 0]) < l / 2) & (np.abs(local[:, 1]) < w / 2)
                  & (np.abs(local[:, 2] - h / 2) <= h / 2))
        counts.append(int(inside.sum()))
    return counts


def simulate_frame(world: 'SynthTown', trav: 'Traversal', k: int, t: float, s: float,
                   with_images: bool = True) -> FrameData:
    """Record keyframe ``k`` of drive ``trav`` at time ``t`` (ego arclength ``s``)."""
    e2g = world.ego2global(trav, s)
    scene = world.ray_scene(trav, t)
    rng = np.random.default_rng([trav.seed, k])
    rig = world.rig
    lidar2global = e2g @ rig.lidar.lidar2ego
    points = scan_lidar(scene, lidar2global, rig.lidar, rng)
    images = {}
    if with_images:
        for cam in rig.cameras:
            images[cam.name], _ = render_camera(scene, e2g @ cam.cam2ego, cam.K, cam.hw,
                                                trav.light, rng)
    pts_global = points[:, :3].astype(np.float64) @ lidar2global[:3, :3].T + lidar2global[:3, 3]
    boxes = []
    for agent, base, yaw, rot in world.agents_at(trav, t):
        if np.hypot(*(base[:2] - e2g[:2, 3])) > world.preset.annotation_range:
            continue
        boxes.append(dict(uid=agent.uid, cls=agent.cls, attribute=agent.attribute,
                          bottom=base, size=np.asarray(agent.size, dtype=np.float64),
                          yaw=float(yaw), rotation=rot, static=agent.static))
    for b, n in zip(boxes, count_points_in_boxes(pts_global, boxes)):
        b['num_pts'] = n
    return FrameData(k=k, t=float(t), ego2global=e2g, points=points, images=images,
                     boxes=boxes)
