"""Featurizing past-traversal depth maps and pooling them across traversals (paper sec. 3.3).

Shape legend: B batch, N cameras (multi-view samples), T traversals, H x W input, C
channels, h_l x w_l level l.

Every featurizer takes monocular samples, depth (B, T, H, W) with mask (B, T), and
multi-view ones, depth (B, N, T, H, W) with mask (B, N, T) or (B, T) (the same
traversals for every camera); multi-view input is folded camera-major into B * N images
(:func:`fold_views`), the layout of the image features of multi-view detectors, and the
outputs are per image (B * N, C, h_l, w_l).

Input depth maps are raw metres with -1 where empty (``ops.render_depth``); a validity
mask (B, T) marks real traversals (LoadPastTraversals pads with masked empty ones).

Depth encoding (what the CNN sees, :func:`encode_depth`): the authors feed raw metres
('raw'). That works with a pretrained, norm-frozen ResNet whose first BN rescales it; from
random init a unit-range input trains far better, so the CPU-sized configs use 'scaled'
(metres / ``depth_scale``) or 'inverse' (``depth_scale`` / metres). Empty pixels stay -1
in every encoding, below every valid value (valid ones are > 0), so they stay
distinguishable.
"""
from typing import Optional, Sequence, Tuple

import torch
import torch.nn.functional as F
from mmdet3d.registry import MODELS
from mmengine.model import BaseModule
from torch import Tensor

__all__ = ['DepthFeaturizer', 'DownsampleAverage', 'pool_traversals', 'encode_depth',
           'fold_views']

DEPTH_ENCODINGS = ('raw', 'scaled', 'inverse')


def encode_depth(depth: torch.Tensor, encoding: str = 'raw',
                 depth_scale: float = 1.0) -> torch.Tensor:
    """The featurizer's input from depth maps in metres.

    Args:
        depth (Tensor): (..., H, W) metres, <= 0 (-1) where empty.
        encoding (str): 'raw' (metres, the authors'), 'scaled' (``depth / depth_scale``) or
            'inverse' (``depth_scale / depth``).
        depth_scale (float): The constant of 'scaled' / 'inverse'.

    Returns:
        Tensor: same shape; -1 where empty, > 0 elsewhere. Never edits ``depth``.
    """
    if encoding not in DEPTH_ENCODINGS:
        raise ValueError(f'depth encoding must be one of {DEPTH_ENCODINGS}, got {encoding!r}')
    if encoding == 'raw':
        return depth
    valid = depth > 0
    safe = torch.where(valid, depth, torch.ones_like(depth))
    value = safe / depth_scale if encoding == 'scaled' else depth_scale / safe
    return torch.where(valid, value, torch.full_like(depth, -1.0))


def fold_views(depth: torch.Tensor, mask: torch.Tensor) -> Tuple[torch.Tensor, torch.Tensor]:
    """Depth maps and mask as per-image (B', T, H, W) and (B', T).

    (B, T, H, W) with (B, T) pass through; (B, N, T, H, W) with (B, N, T) or (B, T) become
    (B * N, T, H, W) and (B * N, T), camera-major within a sample (image b * N + n).

    Raises:
        ValueError: for any other shapes, naming them.
    """
    if depth.dim() == 4 and mask.shape == depth.shape[:2]:
        return depth, mask
    if depth.dim() == 5:
        b, n, t = depth.shape[:3]
        if mask.shape == (b, t):
            mask = mask[:, None].expand(b, n, t)
        if mask.shape == (b, n, t):
            return depth.reshape(b * n, t, *depth.shape[3:]), mask.reshape(b * n, t)
    raise ValueError(f'depth must be (B, T, H, W) with mask (B, T), or (B, N, T, H, W) with '
                     f'mask (B, N, T) or (B, T); got {tuple(depth.shape)} and '
                     f'{tuple(mask.shape)}')


def pool_traversals(feats: Tensor, mask: Tensor, mode: str = 'mean') -> Tensor:
    """Order-invariant pooling over traversals.

    Args:
        feats (Tensor): (B, T, C, h, w).
        mask (Tensor): (B, T) bool, True for real traversals.
        mode (str): 'mean' (masked mean; the paper's default) or 'max' (masked max).

    Returns:
        Tensor: (B, C, h, w); zeros for a sample without any real traversal.
    """
    m = mask.to(feats.dtype)[:, :, None, None, None]
    if mode == 'mean':
        return (feats * m).sum(1) / m.sum(1).clamp(min=1.0)
    if mode == 'max':
        neg = torch.finfo(feats.dtype).min
        pooled = feats.masked_fill(~mask[:, :, None, None, None], neg).amax(1)
        return torch.where(mask.any(1)[:, None, None, None], pooled, torch.zeros_like(pooled))
    raise ValueError(f"mode must be 'mean' or 'max', got {mode!r}")


@MODELS.register_module()
class DepthFeaturizer(BaseModule):
    """ResNet (1 input channel) + optional FPN over each traversal's depth map, then pooled.

    Args:
        backbone (dict): An mmdet backbone config; default ResNet-18, in_channels 1, as
            the authors (``norm_eval=True``: BN statistics frozen; set
            ``norm_cfg.requires_grad`` for their "bn_grad" variant). A local pretrained
            checkpoint goes in ``backbone.init_cfg = dict(type='Pretrained',
            checkpoint=PATH)``; with the authors' ``resnet18_v1c`` the deep-stem conv1/bn1
            do not match and stay random while layer1-4 load (non-strict).
        neck (dict, optional): An mmdet neck (default FPN [64, 128, 256, 512] -> 128, start
            level 1, 5 outputs: strides 8..128, as the authors). None: backbone levels.
        pool (str): 'mean' or 'max' across traversals.
        depth_encoding (str): 'raw' (the authors'), 'scaled' or 'inverse'; see
            :func:`encode_depth`. Defaults to 'raw'.
        depth_scale (float): Its constant, in metres. Defaults to 1.
        init_cfg (dict, optional): mmengine init config.

    Attributes:
        out_channels (int | None): Channels of every output level (the neck's); None
            without a neck (the backbone levels differ).
    """

    def __init__(self,
                 backbone: dict = dict(type='mmdet.ResNet', depth=18, in_channels=1,
                                       num_stages=4, out_indices=(0, 1, 2, 3),
                                       style='pytorch', norm_eval=True,
                                       norm_cfg=dict(type='BN', requires_grad=True),
                                       init_cfg=None),
                 neck: Optional[dict] = dict(type='mmdet.FPN', in_channels=[64, 128, 256, 512],
                                             out_channels=128, start_level=1,
                                             add_extra_convs='on_output', num_outs=5,
                                             relu_before_extra_convs=True),
                 pool: str = 'mean', depth_encoding: str = 'raw', depth_scale: float = 1.0,
                 init_cfg: Optional[dict] = None):
        super().__init__(init_cfg=init_cfg)
        if pool not in ('mean', 'max'):
            raise ValueError(f"pool must be 'mean' or 'max', got {pool!r}")
        if depth_encoding not in DEPTH_ENCODINGS:
            raise ValueError(f'depth_encoding must be one of {DEPTH_ENCODINGS}, got '
                             f'{depth_encoding!r}')
        self.backbone = MODELS.build(backbone)
        self.neck = MODELS.build(neck) if neck is not None else None
        self.pool = pool
        self.depth_encoding, self.depth_scale = depth_encoding, float(depth_scale)
        self.out_channels = int(neck['out_channels']) if neck is not None else None

    def forward(self, depth: torch.Tensor, mask: torch.Tensor) -> Tuple[torch.Tensor, ...]:
        """Pooled depth features.

        Args:
            depth (Tensor): (B, T, H, W) or (B, N, T, H, W) depth maps (metres, -1 empty).
            mask (Tensor): (B, T) or (B, N, T) bool.

        Returns:
            tuple[Tensor]: per level (B, C, h_l, w_l), or (B * N, C, h_l, w_l).
        """
        depth, mask = fold_views(depth, mask)
        b, t, h, w = depth.shape
        x = encode_depth(depth, self.depth_encoding, self.depth_scale).reshape(b * t, 1, h, w)
        feats = self.backbone(x)
        if self.neck is not None:
            feats = self.neck(feats)
        return tuple(pool_traversals(f.view(b, t, *f.shape[1:]), mask.bool(), self.pool)
                     for f in feats)


@MODELS.register_module()
class DownsampleAverage(BaseModule):
    """The non-learned "Down.+Avg." ablation: each depth map bilinearly resized to every
    level, averaged over the real traversals: one channel per level.

    Args:
        strides (Sequence[int]): Level strides (FCOS3D: 8, 16, 32, 64, 128).
        depth_encoding (str): As DepthFeaturizer; applied before resizing. Defaults to
            'raw' (the authors').
        depth_scale (float): Its constant. Defaults to 1.
    """
    out_channels = 1

    def __init__(self, strides: Sequence[int] = (8, 16, 32, 64, 128),
                 depth_encoding: str = 'raw', depth_scale: float = 1.0,
                 init_cfg: Optional[dict] = None):
        super().__init__(init_cfg=init_cfg)
        if depth_encoding not in DEPTH_ENCODINGS:
            raise ValueError(f'depth_encoding must be one of {DEPTH_ENCODINGS}, got '
                             f'{depth_encoding!r}')
        self.strides = tuple(strides)
        self.depth_encoding, self.depth_scale = depth_encoding, float(depth_scale)

    def forward(self, depth: Tensor, mask: Tensor,
                sizes: Optional[Sequence[Tuple[int, int]]] = None) -> Tuple[Tensor, ...]:
        """Args: depth (B, T, H, W) or (B, N, T, H, W), mask (B, T) or (B, N, T), sizes:
        optional per-level (h_l, w_l) (default ceil(H / stride)). Returns: tuple of
        (B, 1, h_l, w_l) (multi-view: B * N images)."""
        depth, mask = fold_views(depth, mask)
        b, t, h, w = depth.shape
        x = encode_depth(depth, self.depth_encoding, self.depth_scale).reshape(b * t, 1, h, w)
        sizes = sizes or [(-(-h // s), -(-w // s)) for s in self.strides]
        out = []
        for size in sizes:
            d = F.interpolate(x, size=tuple(size), mode='bilinear', align_corners=False)
            out.append(pool_traversals(d.view(b, t, 1, *d.shape[-2:]), mask.bool(), 'mean'))
        return tuple(out)
