"""The pinhole projection: the one place where points become pixels.

Convention (the renderer's and every caller's): ``q = lidar2img @ [x, y, z, 1]`` with
``lidar2img = pixel_aug @ cam2img @ lidar2cam @ inv(lidar_aug)``; depth is ``q[2]`` (the
camera-frame z) and the pixel ``(q[0] / q[2], q[1] / q[2])``, continuous, pixel ``j``
covering ``[j, j + 1)``. The inverse (a pixel at a depth back to the LiDAR frame, Lift-
Splat's frustum) is ``inv(lidar2img) @ [u d, v d, d, 1]``.
"""
from typing import Optional, Tuple

import numpy as np
from mmdet3d.structures import points_cam2img

from .augmentation import as_matrix4, projective_pixel_map

__all__ = ['compose_lidar2img', 'project_to_image', 'image_extent']


def compose_lidar2img(cam2img, lidar2cam, img_aug: Optional[np.ndarray] = None,
                      lidar_aug: Optional[np.ndarray] = None) -> np.ndarray:
    """The projection of the (augmented) LiDAR frame into the (augmented) image.

    Args:
        cam2img: (3, 3) / (4, 4) intrinsics of the ORIGINAL image (unedited).
        lidar2cam: (4, 4) of the un-augmented LiDAR frame.
        img_aug: ``img_aug_matrix`` of the image (on ``[u, v, d, 1]``), or None.
        lidar_aug: ``lidar_aug_matrix`` of the scene (``p_aug = M @ p``), or None.

    Returns:
        np.ndarray: (4, 4) float64 acting on augmented LiDAR points.
    """
    m = as_matrix4(cam2img) @ as_matrix4(lidar2cam)
    if img_aug is not None:
        m = projective_pixel_map(img_aug) @ m
    if lidar_aug is not None:
        m = m @ np.linalg.inv(as_matrix4(lidar_aug))
    return m


def project_to_image(points_cam, cam2img) -> Tuple[np.ndarray, np.ndarray]:
    """Pixels and depths of camera-frame points (mmdet3d's ``points_cam2img``).

    Args:
        points_cam (np.ndarray): (K, 3) points in the camera frame.
        cam2img: (3, 3) / (4, 4) intrinsics.

    Returns:
        tuple: (K, 2) pixels (u, v) and (K,) depths (camera z). Points at z <= 0 get
        meaningless pixels: filter them by depth first.
    """
    pts = np.asarray(points_cam, np.float64).reshape(-1, 3)
    uvd = points_cam2img(pts, as_matrix4(cam2img), with_depth=True)
    return np.asarray(uvd[:, :2]), np.asarray(uvd[:, 2])


def image_extent(corners_cam, cam2img, img_hw) -> np.ndarray:
    """The 2D box ``[x0, y0, x1, y1]`` of projected corners, clipped to the image.

    Args:
        corners_cam (np.ndarray): (8, 3) box corners in the camera frame, all in front.
        cam2img: intrinsics.
        img_hw (tuple[int, int]): (H, W).
    """
    uv, _ = project_to_image(corners_cam, cam2img)
    h, w = img_hw
    x0, y0 = np.clip(uv.min(0), 0, [w - 1, h - 1])
    x1, y1 = np.clip(uv.max(0), 0, [w - 1, h - 1])
    return np.array([x0, y0, x1, y1])
