"""The pinhole projection: the one place where points become pixels.

Convention (the renderer's and every caller's): ``q = lidar2img @ [x, y, z, 1]`` with
``lidar2img = pixel_aug @ cam2img @ lidar2cam @ inv(lidar_aug)``; depth is ``q[2]`` (the
camera-frame z) and the pixel ``(q[0] / q[2], q[1] / q[2])``, continuous, pixel ``j``
covering ``[j, j + 1)``. The inverse (a pixel at a depth back to the LiDAR frame, Lift-
Splat's frustum) is ``inv(lidar2img) @ [u d, v d, d, 1]``.
"""
from typing import Mapping, Optional, Tuple

import numpy as np
from mmdet3d.structures import points_cam2img
from numpy.typing import ArrayLike

from .augmentation import as_matrix4, projective_pixel_map

__all__ = ['compose_lidar2img', 'multiview_lidar2img', 'project_to_image', 'image_extent']


def compose_lidar2img(cam2img: ArrayLike, lidar2cam: ArrayLike,
                      img_aug: Optional[np.ndarray] = None,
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


def multiview_lidar2img(records: Mapping) -> np.ndarray:
    """The projections of a multi-view sample's cameras, read from its records (a
    pipeline's ``results`` or a packed meta): the one policy for which intrinsics hold.

    With ``img_aug_matrix`` recorded (RandomImageAug3D), the image augmentation is that
    record and the intrinsics are the loaded ones (``ori_cam2img``, else ``cam2img``);
    without it, ``cam2img`` is used as it is (a transform that edits the intrinsics in
    place then holds the image augmentation). ``lidar_aug_matrix`` is applied when
    recorded.

    Args:
        records (Mapping): ``lidar2cam`` (N x (4, 4)), ``cam2img`` (N), optionally
            ``ori_cam2img``, ``img_aug_matrix``, ``lidar_aug_matrix``, ``sample_idx``.

    Returns:
        np.ndarray: (N, 4, 4) float64, :func:`compose_lidar2img` per camera.

    Raises:
        ValueError: for both records of the image augmentation at once (``cam2img``
            edited in place and ``img_aug_matrix``), or for lists of different lengths;
            the message names the sample.
    """
    lidar2cam, cam2img = records['lidar2cam'], records['cam2img']
    n, sample = len(lidar2cam), records.get('sample_idx')
    img_aug = records.get('img_aug_matrix')
    if img_aug is None:
        img_aug = [None] * n
    else:
        ori = records.get('ori_cam2img')
        ori = cam2img if ori is None else ori
        if any(not np.allclose(as_matrix4(a), as_matrix4(b)) for a, b in zip(cam2img, ori)):
            raise ValueError(f'sample {sample}: cam2img was edited in place and '
                             'img_aug_matrix recorded as well (two records of the image '
                             'augmentation); record it with RandomImageAug3D only')
        cam2img = ori
    if len(cam2img) != n or len(img_aug) != n:
        raise ValueError(f'sample {sample}: {n} lidar2cam but {len(cam2img)} cam2img and '
                         f'{len(img_aug)} img_aug_matrix')
    lidar_aug = records.get('lidar_aug_matrix')
    return np.stack([compose_lidar2img(cam2img[i], lidar2cam[i], img_aug[i], lidar_aug)
                     for i in range(n)])


def project_to_image(points_cam: np.ndarray,
                     cam2img: ArrayLike) -> Tuple[np.ndarray, np.ndarray]:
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


def image_extent(corners_cam: np.ndarray, cam2img: ArrayLike,
                 img_hw: Tuple[int, int]) -> np.ndarray:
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
