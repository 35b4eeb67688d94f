"""Moving z-up boxes between z-up frames (LiDAR, ego, global): the one place for it.

Box layout (mmdet3d LiDAR convention): ``[x, y, z, l, w, h, yaw, ...]``, (x, y, z) the
bottom centre, yaw the heading of the length axis, counter-clockwise about z from +x.

Shapes: N boxes, D >= 7 box dims.
"""
import numpy as np

__all__ = ['transform_lidar_boxes']


def transform_lidar_boxes(boxes, src2dst):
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
    heading = np.stack([np.cos(boxes[:, 6]), np.sin(boxes[:, 6]), np.zeros(len(boxes))], 1)
    heading = heading @ rt[:3, :3].T
    out[:, 6] = np.arctan2(heading[:, 1], heading[:, 0])
    return out
