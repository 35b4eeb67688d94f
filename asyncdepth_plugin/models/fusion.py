"""Fusing depth features with image features, level by level (paper sec. 3.3).

Shape legend: B batch, C_i image channels, C_d depth channels, h_l x w_l level l.
"""
from typing import Optional, Sequence, Tuple

import torch
import torch.nn as nn
from mmdet3d.registry import MODELS
from mmengine.model import BaseModule
from torch import Tensor

__all__ = ['FusionConcat']


@MODELS.register_module()
class FusionConcat(BaseModule):
    """Concatenate depth features to image features per level.

    With ``out_channels`` each level is projected back by a 1x1 conv, so an unchanged head
    (``in_channels = out_channels``) fits; without it the output has C_i + C_d channels and
    the head's ``in_channels`` must be widened (the authors' way: 256 + 128 = 384).

    Args:
        img_channels (int): C_i. Required with ``out_channels``.
        depth_channels (int): C_d. Required with ``out_channels``.
        out_channels (int, optional): Channels after the 1x1 projection.
        num_levels (int): Number of levels (for the projections). Defaults to 5.
        depth_levels (Sequence[int], optional): Which depth-featurizer levels are fused,
            in order, with the image levels (Lift-Splat: ``[0]``, the stride-8 level of
            the featurizer's FPN). Defaults to all, one per image level.
    """

    def __init__(self, img_channels: Optional[int] = None, depth_channels: Optional[int] = None,
                 out_channels: Optional[int] = None, num_levels: int = 5,
                 depth_levels: Optional[Sequence[int]] = None,
                 init_cfg: Optional[dict] = None) -> None:
        super().__init__(init_cfg=init_cfg)
        self.out_channels = out_channels
        self.depth_levels = None if depth_levels is None else [int(i) for i in depth_levels]
        if out_channels is not None:
            if img_channels is None or depth_channels is None:
                raise ValueError('out_channels needs img_channels and depth_channels')
            self.proj = nn.ModuleList(
                nn.Conv2d(img_channels + depth_channels, out_channels, 1)
                for _ in range(num_levels))

    def fused_channels(self, img_channels: int, depth_channels: int) -> int:
        """Channels of each fused level, for image / depth levels of these widths."""
        if self.out_channels is not None:
            return int(self.out_channels)
        return int(img_channels) + int(depth_channels)

    def forward(self, img_feats: Sequence[Tensor],
                depth_feats: Sequence[Tensor]) -> Tuple[Tensor, ...]:
        """Args: img_feats, depth_feats: tuples of (B, C, h_l, w_l). Returns: the fused
        tuple, (B, C_i + C_d or out_channels, h_l, w_l) per level."""
        if self.depth_levels is not None:
            if max(self.depth_levels) >= len(depth_feats):
                raise ValueError(f'depth_levels {self.depth_levels} but the depth branch '
                                 f'gives {len(depth_feats)} levels')
            depth_feats = tuple(depth_feats[i] for i in self.depth_levels)
        if len(img_feats) != len(depth_feats):
            raise ValueError(f'{len(img_feats)} image levels but {len(depth_feats)} depth '
                             'levels')
        out = []
        for lvl, (fi, fd) in enumerate(zip(img_feats, depth_feats)):
            if fi.shape[0] != fd.shape[0] or fi.shape[-2:] != fd.shape[-2:]:
                raise ValueError(f'level {lvl}: image features {tuple(fi.shape)} and depth '
                                 f'features {tuple(fd.shape)} differ in batch or size')
            x = torch.cat([fi, fd.to(fi.dtype)], 1)
            out.append(self.proj[lvl](x) if self.out_channels is not None else x)
        return tuple(out)
