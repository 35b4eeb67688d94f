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
    """(4, 4) map from the original image's pixels to the final image's, acting on
    ``[u z, v z, z, 1]`` (so depth is unchanged), read from what the pipeline recorded.

    1. ``img_aug_matrix`` (4, 4, BEVFusion's convention: acting on ``[u, v, d, 1]``), when
       a transform records the whole image augmentation itself (``RandomImageAug3D``:
       resize, crop, flip and rotation). ``cam2img`` must then be unedited.
    2. Otherwise the edits of mmdet3d's image transforms to ``cam2img``, which every one of
       them makes in place (Resize3D / RandomResize3D scale it, RandomCrop3D shifts it,
       RandomFlip3D moves the principal point to ``W - c_u`` for a mirrored world when the
       sample carries ``centers_2d``): ``cam2img @ mirror @ inv(ori_cam2img)``, whatever the
       order of the transforms. A flip that did not edit ``cam2img`` (no ``centers_2d``,
       e.g. at test time) is applied last, about the final width (right after resizes too,
       which scale that width; with a crop the order is unknown and it raises).
    3. Without ``ori_cam2img``, ``cam2img`` is taken as the original and the map is built
       from ``scale_factor``, then ``img_crop_offset``, then a horizontal ``flip``.

    Checked against mmdet's ``homography_matrix`` where one was recorded (RandomFlip3D
    records its flip there): a rotation or shear that only the homography knows (mmdet's
    Rotate / Shear, which update neither ``cam2img`` nor the 3D labels) raises
    NotImplementedError, a flip the two records disagree on raises ValueError, and so do
    AffineResize / RandomShiftScale warps (SMOKE-style pipelines), rather than misaligned
    maps. A ``scale_factor`` that ``cam2img`` does not show comes from mmdet.Resize, which
    edits no intrinsics (FCOS3D divides the factor out at prediction) but records the
    homography: the homography, which then holds the whole map, is used; with a crop as
    well it raises (this check assumes one resize per pipeline). Padding at the bottom and
    right moves no pixel.
    """
    if results.get('trans_mat') is not None or 'affine_aug' in results:
        raise NotImplementedError(
            'AsyncDepthRenderer: AffineResize / RandomShiftScale warps are not supported '
            f'({_where(results)}); use Resize3D / RandomCrop3D / RandomFlip3D, or a '
            'transform that records img_aug_matrix')
    ori = results.get('ori_cam2img')
    if results.get('img_aug_matrix') is not None:
        b = np.asarray(results['img_aug_matrix'], np.float64)
        if b.shape != (4, 4) or np.any(b[:2, 2] != 0) or not np.allclose(b[2:], np.eye(4)[2:]):
            raise ValueError(f'img_aug_matrix must be a (4, 4) pixel map acting on [u, v, d, '
                             f'1] for a monocular sample, got {b.tolist()} ({_where(results)})')
        if ori is not None and not np.allclose(_as4(results['cam2img']), _as4(ori)):
            raise ValueError('AsyncDepthRenderer: img_aug_matrix and an edited cam2img '
                             f'(two records of the augmentation; {_where(results)})')
        return _pixel_map(b[:2, :2], b[:2, 3])
    flipped = bool(results.get('flip'))
    if flipped and results.get('flip_direction', 'horizontal') != 'horizontal':
        raise NotImplementedError(f"AsyncDepthRenderer: a {results['flip_direction']!r} "
                                  f'image flip ({_where(results)})')
    if ori is not None:
        edited = flipped and 'centers_2d' in results
        mirror = np.diag([-1.0 if edited else 1.0, 1.0, 1.0, 1.0])
        m = _as4(results['cam2img']) @ mirror @ np.linalg.inv(_as4(ori))
        if flipped and not edited:
            if np.any(np.asarray(results.get('img_crop_offset', 0)) != 0):
                raise NotImplementedError(
                    'AsyncDepthRenderer: a flip that did not edit cam2img (the sample has '
                    'no centers_2d, e.g. a test-time flip) together with RandomCrop3D: their '
                    f'order is not recorded ({_where(results)})')
            m = _hflip(results['img_shape'][1]) @ m
    else:
        sf = _scale_factor(results)
        offset = results.get('img_crop_offset')
        m = _pixel_map(np.diag(np.ones(2) if sf is None else sf),
                       np.zeros(2) if offset is None else -np.asarray(offset, np.float64))
        if flipped:
            m = _hflip(results['img_shape'][1]) @ m
    h = results.get('homography_matrix')
    h = None if h is None else np.asarray(h, np.float64)
    _check_homography(h, m, results)
    sf = _scale_factor(results)
    if ori is not None and sf is not None and m[0, 1] == 0 and m[1, 0] == 0:
        if not np.allclose(np.abs(m[[0, 1], [0, 1]]), sf, rtol=1e-4):
            # a resize that left cam2img as it was (mmdet.Resize; FCOS3D divides its
            # scale_factor out at prediction): mmdet's homography then holds the whole map
            crop = np.any(np.asarray(results.get('img_crop_offset', 0)) != 0)
            if h is None or crop or not np.allclose(np.abs(np.diag(h)[:2]), sf, rtol=1e-4):
                raise ValueError(
                    f'AsyncDepthRenderer: scale_factor is {sf.tolist()} but cam2img shows a '
                    f'scale of {np.abs(m[[0, 1], [0, 1]]).tolist()} and no homography_matrix '
                    f'records it without a crop ({_where(results)})')
            m = _pixel_map(h[:2, :2], h[:2, 2])
    return m


def _check_homography(h, m, results):
    if h is None:
        return
    if h.shape != (3, 3) or h[0, 1] != 0 or h[1, 0] != 0 or not np.allclose(h[2], [0, 0, 1]):
        raise NotImplementedError(
            'AsyncDepthRenderer: homography_matrix records a rotation, shear or '
            'perspective warp that cam2img does not show (mmdet geometric transforms); '
            f'use a transform that records img_aug_matrix ({_where(results)})')
    if np.sign(h[0, 0]) != np.sign(m[0, 0]) or np.sign(h[1, 1]) != np.sign(m[1, 1]):
        raise ValueError(
            f'AsyncDepthRenderer: homography_matrix {h.tolist()} and cam2img disagree on '
            f'the flip ({_where(results)}); a flip that edits neither cam2img nor the '
            'flip keys consistently ran')


def _where(results):
    return f"sample {results.get('sample_idx')}, image {results.get('img_path')}"


def _pixel_map(linear, shift):
    """(4, 4) on ``[u z, v z, z, 1]`` of the pixel map ``p -> linear @ p + shift``."""
    m = np.eye(4)
    m[:2, :2], m[:2, 2] = linear, shift
    return m


def _hflip(width):
    return _pixel_map(np.diag([-1.0, 1.0]), [width, 0.0])


def _scale_factor(results):
    """The recorded ``scale_factor`` as (2,) (w, h) factors, or None."""
    sf = results.get('scale_factor')
    if sf is None:
        return None
    sf = np.asarray(sf, np.float64).reshape(-1)
    return np.repeat(sf, 2) if sf.size == 1 else sf[:2]


def _as4(k):
    k = np.asarray(k, np.float64)
    m = np.eye(4)
    m[:k.shape[0], :k.shape[1]] = k
    return m


@TRANSFORMS.register_module()
class AsyncDepthRenderer(BaseTransform):
    """Render one depth map per traversal for a monocular sample (FCOS3D pipelines).

    Put it after every image augmentation. The projection is ``image_aug @ ori_cam2img @
    lidar2cam``: the intrinsics before augmentation (``ori_cam2img``, recorded by the
    dataset or by LoadPastTraversals; transforms such as Resize3D / RandomFlip3D edit
    ``cam2img`` in place) and the image augmentation that the transforms recorded
    (:func:`image_aug_matrix`: resize, crop, flip, rotation; padding at the bottom and
    right moves no pixel, and the data preprocessor pads the maps with -1 like the
    images), so the maps stay aligned with the final image. 3D augmentation of the
    current frame (GlobalRotScaleTrans, a BEV flip) changes neither the image nor
    ``lidar2cam``, and the past points are left in the un-augmented current LiDAR frame,
    so it leaves the maps as they are. Rule: max depth per pixel, -1 where empty
    (``ops.render_depth``).

    Required keys: ``past_points`` (T arrays (P_t, 3)), ``past_mask`` (T,), ``lidar2cam``
    (4, 4), ``ori_cam2img`` (or ``cam2img`` when no transform edited it), ``img_shape``,
    and the augmentation records read by :func:`image_aug_matrix`;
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
        k = results.get('ori_cam2img')
        k = _as4(results['cam2img'] if k is None else k)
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
