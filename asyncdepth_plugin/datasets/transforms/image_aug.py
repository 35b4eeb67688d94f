"""RandomImageAug3D: resize, crop, flip and rotate images in one warp, recording the map.

For camera pipelines whose detector undoes the image augmentation itself (Lift-Splat /
BEVFusion-style view transforms read ``img_aug_matrix``), and for any pipeline that wants a
rotation, which mmdet3d's monocular transforms do not offer. It edits neither ``cam2img``
nor 3D labels: monocular 3D heads that decode with ``cam2img`` (FCOS3D) should keep
Resize3D / RandomCrop3D / RandomFlip3D instead.

Convention of ``img_aug_matrix`` (BEVFusion's): a (4, 4) matrix acting on ``[u, v, d, 1]``
(pixel after the perspective division, depth, 1): the 2 x 2 block is rotation and scale,
column 3 the pixel translation, depth untouched.
"""
from types import ModuleType
from typing import Optional, Tuple, Union

import cv2
import numpy as np
from mmcv.transforms import BaseTransform
from mmdet3d.registry import TRANSFORMS

__all__ = ['RandomImageAug3D', 'sample_image_aug']


def sample_image_aug(src_hw: Tuple[int, int], final_hw: Tuple[int, int],
                     resize_lim: Tuple[float, float], bot_pct_lim: Tuple[float, float],
                     rot_lim: Tuple[float, float], rand_flip: bool, train: bool,
                     rng: Union[np.random.Generator, ModuleType],
                     rotate_first: bool = False) -> Tuple[np.ndarray, dict]:
    """The (3, 3) pixel map of one draw: resize, crop to ``final_hw``, flip, rotate about
    the final image's centre; with ``rotate_first`` (the authors' ``rotate_first=True``)
    rotate the source image about ITS centre first, then resize, crop and flip. Test mode:
    the middle of ``resize_lim``, the middle of ``bot_pct_lim``, a horizontally centred
    crop, no flip, no rotation."""
    h0, w0 = src_hw
    fh, fw = final_hw
    if train:
        scale = rng.uniform(*resize_lim)
        bot = rng.uniform(*bot_pct_lim)
        flip = bool(rand_flip and rng.random() < 0.5)
        angle = rng.uniform(*rot_lim)
    else:
        scale, bot, flip, angle = np.mean(resize_lim), np.mean(bot_pct_lim), False, 0.0
    nh, nw = h0 * scale, w0 * scale
    top = int((1 - bot) * nh) - fh
    left = int(rng.uniform(0, max(0.0, nw - fw))) if train else int(max(0.0, nw - fw) / 2)
    m = np.array([[scale, 0, -left], [0, scale, -top], [0, 0, 1.0]])
    if angle and rotate_first:
        m = m @ _rotation(angle, w0 / 2, h0 / 2)
    if flip:
        m = np.array([[-1.0, 0, fw], [0, 1, 0], [0, 0, 1]]) @ m
    if angle and not rotate_first:
        m = _rotation(angle, fw / 2, fh / 2) @ m
    return m, dict(scale=scale, crop=(left, top), flip=flip, rotate=angle)


def _rotation(angle: float, cx: float, cy: float) -> np.ndarray:
    """(3, 3) rotation by ``angle`` degrees (from +u towards +v) about (cx, cy)."""
    c, s = np.cos(np.deg2rad(angle)), np.sin(np.deg2rad(angle))
    return np.array([[c, -s, cx - c * cx + s * cy], [s, c, cy - s * cx - c * cy],
                     [0, 0, 1.0]])


@TRANSFORMS.register_module()
class RandomImageAug3D(BaseTransform):
    """Resize, crop, flip and rotate each image with one affine warp; record the map.

    Pixel coordinates are continuous with pixel ``j`` covering ``[j, j + 1)`` (the
    renderer's convention); the warp samples pixel centres accordingly.

    Required keys: ``img`` (an array, or a list for multi-view samples).
    Modified keys: ``img``, ``img_shape``, ``pad_shape``.
    Added keys: ``img_aug_matrix`` ((4, 4), or a list of them, see the module docstring),
    ``img_aug`` (the draw of each image: scale, crop, flip, rotate).

    Args:
        final_hw (tuple[int, int]): Output (H, W).
        resize_lim (tuple[float, float]): Range of the resize factor.
        bot_pct_lim (tuple[float, float]): Range of the fraction of the resized image
            below the crop. Defaults to (0, 0): crops keep the bottom rows.
        rot_lim (tuple[float, float]): Range of the rotation about the image centre in
            degrees, positive from +u towards +v (clockwise on screen). Defaults to (0, 0).
        rand_flip (bool): Flip horizontally with probability 0.5. Defaults to False.
        is_train (bool): Random draws; otherwise the deterministic test setting.
        seed (int, optional): Seed of the transform's own generator (None: numpy's global
            state, reseeded per worker by mmengine).
        rotate_first (bool): Rotate the SOURCE image about its own centre before the
            resize and crop (the authors' ``rotate_first=True`` in their Lift-Splat
            configs; the rotated content then depends on where the crop falls), instead
            of the final image about its centre. Defaults to False.
    """

    def __init__(self, final_hw: Tuple[int, int], resize_lim: Tuple[float, float],
                 bot_pct_lim: Tuple[float, float] = (0.0, 0.0),
                 rot_lim: Tuple[float, float] = (0.0, 0.0), rand_flip: bool = False,
                 is_train: bool = True, seed: Optional[int] = None,
                 rotate_first: bool = False) -> None:
        if len(final_hw) != 2 or min(final_hw) <= 0:
            raise ValueError(f'final_hw must be a positive (H, W), got {final_hw}')
        if not 0 < resize_lim[0] <= resize_lim[1]:
            raise ValueError(f'resize_lim must be 0 < low <= high, got {resize_lim}')
        self.final_hw = tuple(int(x) for x in final_hw)
        self.resize_lim, self.bot_pct_lim, self.rot_lim = resize_lim, bot_pct_lim, rot_lim
        self.rand_flip, self.is_train = rand_flip, is_train
        self.rotate_first = bool(rotate_first)
        self.rng = np.random.default_rng(seed) if seed is not None else np.random

    def _one(self, img):
        m, draw = sample_image_aug(img.shape[:2], self.final_hw, self.resize_lim,
                                   self.bot_pct_lim, self.rot_lim, self.rand_flip,
                                   self.is_train, self.rng, self.rotate_first)
        # cv2 maps pixel centres (integers); ours are at +0.5: conjugate by the shift
        half = np.array([[1, 0, 0.5], [0, 1, 0.5], [0, 0, 1.0]])
        centres = np.linalg.inv(half) @ m @ half
        out = cv2.warpAffine(img, centres[:2], self.final_hw[::-1], flags=cv2.INTER_LINEAR,
                             borderMode=cv2.BORDER_CONSTANT, borderValue=0)
        mat = np.eye(4)
        mat[:2, :2], mat[:2, 3] = m[:2, :2], m[:2, 2]
        return out, mat, draw

    def transform(self, results: dict) -> dict:
        imgs = results['img']
        multi = isinstance(imgs, (list, tuple))
        outs = [self._one(img) for img in (imgs if multi else [imgs])]
        results['img'] = [o[0] for o in outs] if multi else outs[0][0]
        results['img_aug_matrix'] = [o[1] for o in outs] if multi else outs[0][1]
        results['img_aug'] = [o[2] for o in outs] if multi else outs[0][2]
        shape = outs[0][0].shape
        results['img_shape'] = results['pad_shape'] = shape[:2]
        return results

    def __repr__(self):
        return (f'{self.__class__.__name__}(final_hw={self.final_hw}, '
                f'resize_lim={self.resize_lim}, bot_pct_lim={self.bot_pct_lim}, '
                f'rot_lim={self.rot_lim}, rand_flip={self.rand_flip}, '
                f'is_train={self.is_train}, rotate_first={self.rotate_first})')
