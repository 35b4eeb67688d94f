"""AsyncDepthRenderer: depth maps of the past traversals as seen in the FINAL image.

Shape legend: T traversals, H x W the final (augmented, unpadded) image size.
"""
import numpy as np
import torch
from mmcv.transforms import BaseTransform
from mmdet3d.registry import TRANSFORMS

from ...ops import render_depth
from ..lidar_io import load_lidar_bin

__all__ = ['AsyncDepthRenderer', 'image_aug_matrix']


def image_aug_matrix(results):
    """(4, 4) map from original pixel coordinates to the final image's, acting on
    ``[u z, v z, z, 1]``: the recorded resize (``scale_factor``) then the horizontal flip
    (``flip`` with ``flip_direction`` 'horizontal', about the final width). Order-free for
    these two. Crops and rotations are not supported yet and raise."""
    for key in ('img_crop_offset', 'crop_offset', 'rotate', 'affine_aug'):
        val = results.get(key)
        if val is not None and np.any(np.asarray(val, dtype=np.float64) != 0):
            raise NotImplementedError(f'AsyncDepthRenderer: {key!r} augmentation is not '
                                      'supported yet')
    m = np.eye(4)
    sf = results.get('scale_factor')
    if sf is not None:
        sf = np.asarray(sf, dtype=np.float64).reshape(-1)
        m[0, 0], m[1, 1] = sf[0], sf[1] if len(sf) > 1 else sf[0]
    if results.get('flip') and results.get('flip_direction', 'horizontal') == 'horizontal':
        w = results['img_shape'][1]
        flip = np.array([[-1.0, 0, w, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
        m = flip @ m
    return m


@TRANSFORMS.register_module()
class AsyncDepthRenderer(BaseTransform):
    """Render one depth map per traversal for a monocular sample (FCOS3D pipelines).

    Put it after every image augmentation. The projection is ``image_aug @ ori_cam2img @
    lidar2cam`` with the dataset's original intrinsics (``ori_cam2img``; transforms such
    as Resize3D / RandomFlip3D edit ``cam2img`` in place) and the recorded resize and
    flip, so the maps stay aligned with the final image; past points are in the current
    LiDAR frame and untouched by 3D augmentation of the current frame. Rule: max depth
    per pixel, -1 where empty (``ops.render_depth``).

    Required keys: ``past_points`` (T arrays (P_t, 3)), ``past_mask`` (T,), ``lidar2cam``
    (4, 4), ``ori_cam2img`` (or ``cam2img`` when no transform edited it), ``img_shape``;
    with ``sync``: ``lidar_points.lidar_path``, ``num_pts_feats``.
    Added keys: ``past_depth`` (T, H, W) float32 tensor, ``past_mask`` (T,) bool tensor.

    Args:
        sync (bool): Render the CURRENT LiDAR scan as a single traversal instead (the
            paper's SyncDepth oracle). Defaults to False.
    """

    def __init__(self, sync=False):
        self.sync = sync

    def transform(self, results):
        h, w = results['img_shape'][:2]
        k = np.eye(4)
        k_src = np.asarray(results.get('ori_cam2img', results.get('cam2img')), np.float64)
        k[:k_src.shape[0], :k_src.shape[1]] = k_src
        lidar2img = image_aug_matrix(results) @ k @ np.asarray(results['lidar2cam'],
                                                               np.float64)
        l2i = torch.as_tensor(lidar2img, dtype=torch.float32)[None]
        if self.sync:
            lp = results['lidar_points']
            pts = load_lidar_bin(lp['lidar_path'], int(lp['num_pts_feats']))[:, :3]
            clouds, mask = [pts], np.array([True])
        else:
            clouds, mask = results['past_points'], np.asarray(results['past_mask'], bool)
        maps = [render_depth(torch.from_numpy(np.ascontiguousarray(p, np.float32)), l2i,
                             (h, w))[0] for p in clouds]
        results['past_depth'] = torch.stack(maps) if maps else torch.zeros(0, h, w)
        results['past_mask'] = torch.as_tensor(mask, dtype=torch.bool)
        return results

    def __repr__(self):
        return f'{self.__class__.__name__}(sync={self.sync})'
