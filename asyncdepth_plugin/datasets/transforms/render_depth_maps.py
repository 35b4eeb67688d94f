"""AsyncDepthRenderer: depth maps of the past traversals as seen in the FINAL image(s).

Shape legend: N cameras (multi-view samples), T traversals, H x W the final (augmented,
unpadded) image size.

The augmentation maths (reading the records, composing the projection) live in
``asyncdepth_plugin/structures`` (``image_aug_matrix``, ``compose_lidar2img``); this
transform only gathers the inputs and renders.
"""
from typing import Optional, Sequence, Tuple

import numpy as np
import torch
from mmcv.transforms import BaseTransform
from mmdet3d.registry import TRANSFORMS

from ...ops import REDUCTIONS, render_depth
from ...structures import as_matrix4, compose_lidar2img, image_aug_matrix, multiview_lidar2img
from ..lidar_io import load_lidar_bin

__all__ = ['AsyncDepthRenderer', 'RenderDepthTarget', 'current_scan', 'image_aug_matrix']


def current_scan(results: dict) -> np.ndarray:
    """The sample's own LiDAR scan, (P, 3), in the (augmented) LiDAR frame: where a
    ``lidar_aug_matrix`` is recorded the points move with the scene."""
    lp = results.get('lidar_points') or {}
    if 'lidar_path' not in lp:
        raise KeyError('the current LiDAR scan is needed (SyncDepth / depth targets) but '
                       f'sample {results.get("sample_idx")} has no lidar_points.lidar_path')
    pts = load_lidar_bin(lp['lidar_path'], int(lp['num_pts_feats']))[:, :3]
    aug = results.get('lidar_aug_matrix')
    if aug is not None:                  # the scan as the augmented scene holds it
        aug = as_matrix4(aug)
        pts = pts @ aug[:3, :3].T + aug[:3, 3]
    return pts


def in_range(points: np.ndarray, point_range: np.ndarray) -> np.ndarray:
    """The rows of ``points`` (P, >= 3) strictly inside ``point_range``
    ``[x0, y0, z0, x1, y1, z1]`` (the rule of mmdet3d's ``PointsRangeFilter`` as the
    authors' code base applies it: open bounds)."""
    xyz = np.asarray(points)[:, :3]
    keep = np.all((xyz > point_range[:3]) & (xyz < point_range[3:]), axis=1)
    return np.asarray(points)[keep]


@TRANSFORMS.register_module()
class AsyncDepthRenderer(BaseTransform):
    """Render one depth map per traversal and camera: monocular samples (FCOS3D pipelines)
    and multi-view ones (Lift-Splat pipelines).

    Put it after every image and 3D augmentation. Rule: the farthest point per pixel by
    default (``reduce``), -1 where empty (``ops.render_depth``).

    - Monocular samples (``lidar2cam`` one (4, 4)): the projection is ``image_aug @
      ori_cam2img @ lidar2cam``: the intrinsics before augmentation (``ori_cam2img``,
      recorded by the dataset or by LoadPastTraversals; transforms such as Resize3D /
      RandomFlip3D edit ``cam2img`` in place) and the image augmentation that the
      transforms recorded (:func:`~asyncdepth_plugin.structures.image_aug_matrix`:
      resize, crop, flip, rotation, and SMOKE's AffineResize warp after RandomShiftScale
      or alone, :func:`~asyncdepth_plugin.structures.affine_resize_map`; padding at the
      bottom and right moves no pixel, and the data preprocessor pads the maps with -1
      like the images), so the maps stay aligned with the final image. Still refused, with
      an error naming the transform: mmdet's Rotate / Shear / RandomAffine (no 3D label
      follows them), RandomShiftScale without AffineResize, AffineResize on multi-view
      samples or after a resize / crop without RandomShiftScale's record.
    - Multi-view samples (``lidar2cam`` a list of N, as LoadMultiViewImageFromFiles
      gives): camera i uses ``compose_lidar2img(ori_cam2img[i], lidar2cam[i],
      img_aug_matrix[i], lidar_aug_matrix)`` when ``RandomImageAug3D`` recorded the image
      augmentation, else the current ``cam2img`` as it is
      (:func:`~asyncdepth_plugin.structures.multiview_lidar2img`, the same policy as
      the Lift-Splat view transform's); a flip or resize recorded in neither is refused.

    3D augmentation: where a ``lidar_aug_matrix`` is recorded (``RandomSceneAug3D``), the
    past points were moved with the scene and the projection undoes it (``inv(lidar_aug)``);
    mmdet3d's GlobalRotScaleTrans / a BEV flip record none and move neither the past
    points nor ``lidar2cam``, so they leave the maps as they are.

    Required keys: ``past_points`` (T arrays (P_t, 3)), ``past_mask`` (T,), ``lidar2cam``,
    ``ori_cam2img`` (or ``cam2img`` when no transform edited it), ``img_shape``, and the
    augmentation records; with ``sync``: ``lidar_points.lidar_path``, ``num_pts_feats``.
    Added keys: ``past_depth``, (T, H, W) or (N, T, H, W) float32 tensor, and
    ``past_mask``, (T,) bool tensor.

    Args:
        sync (bool): Render the CURRENT LiDAR scan as a single traversal instead (the
            paper's SyncDepth oracle). Defaults to False.
        reduce (str): The point kept where several share a pixel: 'farthest' (the
            paper's rule, favouring the background) or 'nearest' (beyond the paper: a car
            parked in every past drive then shows itself instead of what stands behind
            it; SynthTown study report, "Past maps that keep the nearest point").
            Defaults to 'farthest'.
        point_range (sequence of 6 floats, optional): ``[x0, y0, z0, x1, y1, z1]``: only
            the points strictly inside it, in the (augmented) LiDAR frame the renderer
            receives, reach the maps (the authors' ``PointsRangeFilter`` on the past points
            of their Lift-Splat pipelines, after the 3D augmentation: the point-cloud range,
            z in (-5, 3) m). None (the FCOS3D pipelines, as the authors'): every point.
            Defaults to None.
    """

    def __init__(self, sync: bool = False, reduce: str = 'farthest',
                 point_range: Optional[Sequence[float]] = None):
        if reduce not in REDUCTIONS:
            raise ValueError(f'AsyncDepthRenderer: reduce must be one of '
                             f'{sorted(REDUCTIONS)}, got {reduce!r}')
        self.sync = sync
        self.reduce = reduce
        self.point_range = None
        if point_range is not None:
            r = np.asarray(point_range, np.float32).reshape(-1)
            if r.shape != (6, ) or np.any(r[3:] <= r[:3]):
                raise ValueError('AsyncDepthRenderer: point_range must be [x0, y0, z0, x1, '
                                 f'y1, z1] with each max above its min, got {point_range}')
            self.point_range = r

    def transform(self, results: dict) -> dict:
        h, w = results['img_shape'][:2]
        lidar2img, multi = self.projections(results)
        l2i = torch.as_tensor(lidar2img, dtype=torch.float32)
        if self.sync:
            clouds, mask = [current_scan(results)], np.array([True])
        else:
            clouds, mask = results['past_points'], np.asarray(results['past_mask'], bool)
        if self.point_range is not None:
            clouds = [in_range(p, self.point_range) for p in clouds]
        n = l2i.shape[0]
        maps = [render_depth(torch.from_numpy(np.ascontiguousarray(p, np.float32)), l2i,
                             (h, w), reduce=self.reduce) for p in clouds]   # T x (N, H, W)
        depth = torch.stack(maps, 1) if maps else torch.zeros(n, 0, h, w)  # (N, T, H, W)
        results['past_depth'] = depth if multi else depth[0]
        results['past_mask'] = torch.as_tensor(mask, dtype=torch.bool)
        return results

    @staticmethod
    def projections(results: dict) -> Tuple[np.ndarray, bool]:
        """(N, 4, 4) projections of the (augmented) LiDAR frame into the final images
        (N = 1 for a monocular sample), and whether the sample is multi-view."""
        lidar2cam = results['lidar2cam']
        multi = isinstance(lidar2cam, (list, tuple)) or np.asarray(lidar2cam).ndim == 3
        lidar_aug = results.get('lidar_aug_matrix')
        if not multi:
            k = results.get('ori_cam2img')
            k = as_matrix4(results['cam2img'] if k is None else k)
            # image_aug_matrix() already acts on [u z, v z, z, 1]: compose it outside
            m = image_aug_matrix(results) @ compose_lidar2img(k, lidar2cam,
                                                              lidar_aug=lidar_aug)
            return m[None], False
        if any(results.get(k) is not None for k in ('trans_mat', 'affine_aug')):
            raise NotImplementedError(
                'AsyncDepthRenderer: AffineResize / RandomShiftScale on a multi-view '
                f'sample (monocular only; sample {results.get("sample_idx")})')
        if results.get('img_aug_matrix') is None and (
                results.get('scale_factor') not in (None, 1.0) or results.get('flip')):
            raise NotImplementedError(
                'AsyncDepthRenderer: a multi-view sample augmented without '
                'img_aug_matrix; use RandomImageAug3D for multi-view image '
                f'augmentation (sample {results.get("sample_idx")})')
        return multiview_lidar2img(results), True

    def __repr__(self):
        rng = None if self.point_range is None else self.point_range.tolist()
        return (f'{self.__class__.__name__}(sync={self.sync}, reduce={self.reduce!r}, '
                f'point_range={rng})')


@TRANSFORMS.register_module()
class RenderDepthTarget(BaseTransform):
    """The CURRENT LiDAR scan as a depth map of the final image(s), a training target
    (``depth_supervision``, beyond the paper; the shorthand in docs/experiments.md).

    The projection is AsyncDepthRenderer's, so target and past maps line up pixel for
    pixel; the rule is the NEAREST point per pixel (what the camera sees, as the
    Lift-Splat depth loss renders it), -1 where empty. Put it after every image and 3D
    augmentation; the detector never sees it as an input.

    Required keys: ``lidar_points.lidar_path``, ``lidar2cam``, ``ori_cam2img`` (or
    ``cam2img``), ``img_shape`` and the augmentation records. Added key: ``depth_target``,
    (H, W) or (N, H, W) float32 tensor.
    """

    def transform(self, results: dict) -> dict:
        h, w = results['img_shape'][:2]
        lidar2img, multi = AsyncDepthRenderer.projections(results)
        pts = torch.from_numpy(np.ascontiguousarray(current_scan(results), np.float32))
        depth = render_depth(pts, torch.as_tensor(lidar2img, dtype=torch.float32), (h, w),
                             reduce='nearest')
        results['depth_target'] = depth if multi else depth[0]
        return results
