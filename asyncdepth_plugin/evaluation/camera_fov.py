"""Is a box visible in a camera? (Ithaca365's evaluation keeps only boxes seen by cam0.)

The rule is the nuScenes/Ithaca365 devkits' ``box_in_image`` with ``BoxVisibility.ANY``:
every corner lies more than 0.1 m in front of the camera, and at least one corner projects
inside the image with a depth above 1 m.

Shapes: N boxes, 8 corners.
"""
from typing import Tuple

import numpy as np

__all__ = ['boxes_visible_in_camera']


def boxes_visible_in_camera(corners_ego: np.ndarray, ego2cam: np.ndarray, cam2img: np.ndarray,
                            img_hw: Tuple[int, int]) -> np.ndarray:
    """Visibility of boxes in one camera.

    Args:
        corners_ego (np.ndarray): (N, 8, 3) box corners in the ego frame.
        ego2cam (np.ndarray): (4, 4) ego-to-camera transform.
        cam2img (np.ndarray): (3, 3) or (4, 4) intrinsics.
        img_hw (tuple[int, int]): (H, W) of the raw image.

    Returns:
        np.ndarray: (N,) bool.
    """
    corners_ego = np.asarray(corners_ego, dtype=np.float64).reshape(-1, 8, 3)
    k = np.asarray(cam2img, dtype=np.float64)[:3, :3]
    rt = np.asarray(ego2cam, dtype=np.float64)
    cam = corners_ego @ rt[:3, :3].T + rt[:3, 3]            # (N, 8, 3) camera frame
    z = cam[..., 2]
    uvw = cam @ k.T
    with np.errstate(divide='ignore', invalid='ignore'):
        u, v = uvw[..., 0] / uvw[..., 2], uvw[..., 1] / uvw[..., 2]
    h, w = img_hw
    inside = (u > 0) & (u < w) & (v > 0) & (v < h) & (z > 1.0)
    return inside.any(axis=1) & (z > 0.1).all(axis=1)
