"""RandomSceneAug3D: rotate, scale, flip and translate the whole 3D scene, recording it.

The matrix convention is ``structures.lidar_aug_matrix`` (``p_aug = M @ p``, original ->
augmented LiDAR frame): the ground-truth boxes, the current points and the past points
all move by it, and everything that looks at them through a camera uses
``lidar2cam @ inv(M)`` (``structures.compose_lidar2img``: AsyncDepthRenderer, the Lift-
Splat view transform), so images need no change.
"""
from typing import Sequence

import numpy as np
import torch
from mmcv.transforms import BaseTransform
from mmdet3d.registry import TRANSFORMS

from ...structures import as_matrix4, lidar_aug_matrix

__all__ = ['RandomSceneAug3D']


@TRANSFORMS.register_module()
class RandomSceneAug3D(BaseTransform):
    """One draw of a 3D scene augmentation (BEVFusion's GlobalRotScaleTrans + RandomFlip3D,
    as one recorded matrix).

    Order: rotation about z, scale, flip of x, flip of y, translation (see
    ``structures.lidar_aug_matrix``). Test mode (``is_train=False``): the identity is
    recorded, so the matrix is always there.

    Required keys: none. Modified keys (when present): ``gt_bboxes_3d``
    (LiDARInstance3DBoxes), ``points`` (mmdet3d points), ``past_points`` (T arrays).
    Added keys: ``lidar_aug_matrix`` (4, 4) float64, composed after an earlier one.

    Args:
        rot_range (Sequence[float]): Uniform rotation range in rad. Defaults to (0, 0).
        scale_range (Sequence[float]): Uniform scale range. Defaults to (1, 1).
        translation_std (Sequence[float]): Per-axis Gaussian std in metres (x, y, z).
        flip_x_ratio (float): Probability of ``x -> -x``. Defaults to 0.
        flip_y_ratio (float): Probability of ``y -> -y``. Defaults to 0.
        is_train (bool): Draw at random; else the identity. Defaults to True.
    """

    def __init__(self, rot_range: Sequence[float] = (0.0, 0.0),
                 scale_range: Sequence[float] = (1.0, 1.0),
                 translation_std: Sequence[float] = (0.0, 0.0, 0.0),
                 flip_x_ratio: float = 0.0, flip_y_ratio: float = 0.0,
                 is_train: bool = True):
        self.rot_range, self.scale_range = tuple(rot_range), tuple(scale_range)
        self.translation_std = np.asarray(translation_std, np.float64).reshape(3)
        self.flip_x_ratio, self.flip_y_ratio = float(flip_x_ratio), float(flip_y_ratio)
        self.is_train = is_train

    def transform(self, results: dict) -> dict:
        if self.is_train:
            rot = float(np.random.uniform(*self.rot_range))
            scale = float(np.random.uniform(*self.scale_range))
            flip_x = bool(np.random.rand() < self.flip_x_ratio)
            flip_y = bool(np.random.rand() < self.flip_y_ratio)
            trans = np.random.normal(0.0, 1.0, 3) * self.translation_std
        else:
            rot, scale, flip_x, flip_y, trans = 0.0, 1.0, False, False, np.zeros(3)
        m = lidar_aug_matrix(rot, scale, flip_x, flip_y, trans)
        boxes = results.get('gt_bboxes_3d')
        if boxes is not None and len(boxes):
            boxes.rotate(torch.tensor(rot, dtype=torch.float32))
            boxes.scale(scale)
            if flip_x:
                boxes.flip('vertical')
            if flip_y:
                boxes.flip('horizontal')
            boxes.translate(torch.as_tensor(trans, dtype=torch.float32))
        pts = results.get('points')
        if pts is not None:
            xyz = pts.tensor[:, :3].double().numpy()
            pts.tensor[:, :3] = torch.from_numpy(xyz @ m[:3, :3].T + m[:3, 3]).to(pts.tensor)
        if results.get('past_points') is not None:
            results['past_points'] = [
                (np.asarray(p, np.float64) @ m[:3, :3].T + m[:3, 3]).astype(np.float32)
                for p in results['past_points']]
        prev = results.get('lidar_aug_matrix')
        results['lidar_aug_matrix'] = m if prev is None else m @ as_matrix4(prev)
        return results

    def __repr__(self):
        return (f'{self.__class__.__name__}(rot_range={self.rot_range}, scale_range='
                f'{self.scale_range}, translation_std={self.translation_std.tolist()}, '
                f'flip_x_ratio={self.flip_x_ratio}, flip_y_ratio={self.flip_y_ratio}, '
                f'is_train={self.is_train})')
