"""The BEV decoder of the authors' Lift-Splat (BEVFusion's camera-only decoder), from stock
parts where they exist.

Shape legend: B batch, C channels, Y x X BEV cells.

- :class:`ResidualBEVEncoder`: stages of mmdet ``BasicBlock`` residual blocks (mmdet's
  ``ResLayer``: the first block of a stage carries the stride and a 1x1 projection
  shortcut), one output per stage. The authors' blocks: ``[(2, 128, 2), (2, 256, 2),
  (2, 512, 1)]`` on the 80-channel pooled map.
- :class:`UpsampleBEVNeck`: two of those outputs fused at the finer one's size (the coarse
  one bilinearly resized), a 1x1 + 3x3 conv, then an optional upsampling by
  ``scale_factor`` followed by a 3x3 conv. With ``in_indices=(-1, 0)`` and
  ``scale_factor=2`` the head runs on the grid the encoder received (the authors' LSSFPN:
  a 128 x 128 heatmap on Lyft's 0.8 m cells).
"""
from typing import List, Optional, Sequence, Tuple

import torch
import torch.nn.functional as F
from mmcv.cnn import ConvModule
from mmdet.models.backbones.resnet import BasicBlock
from mmdet.models.layers import ResLayer
from mmdet3d.registry import MODELS
from mmengine.model import BaseModule
from torch import Tensor, nn

__all__ = ['ResidualBEVEncoder', 'UpsampleBEVNeck']


@MODELS.register_module()
class ResidualBEVEncoder(BaseModule):
    """Residual BEV stages; returns every stage's output, finest first.

    Args:
        in_channels (int): Channels of the pooled BEV map.
        blocks (Sequence[tuple[int, int, int]]): ``(num_blocks, out_channels, stride)``
            per stage.
        norm_cfg (dict): Normalisation of the blocks. Defaults to BN.
        init_cfg (dict, optional): mmengine init config.
    """

    def __init__(self, in_channels: int, blocks: Sequence[Sequence[int]],
                 norm_cfg: Optional[dict] = None, init_cfg: Optional[dict] = None) -> None:
        super().__init__(init_cfg=init_cfg)
        norm_cfg = norm_cfg or dict(type='BN')
        self.stages = nn.ModuleList()
        self.out_channels: List[int] = []
        c = int(in_channels)
        for num, out, stride in blocks:
            self.stages.append(ResLayer(BasicBlock, c, int(out), int(num), stride=int(stride),
                                        norm_cfg=norm_cfg))
            c = int(out)
            self.out_channels.append(c)

    def forward(self, x: Tensor) -> Tuple[Tensor, ...]:
        """(B, C, Y, X) -> one (B, C_i, Y_i, X_i) map per stage."""
        outs = []
        for stage in self.stages:
            x = stage(x)
            outs.append(x)
        return tuple(outs)


@MODELS.register_module()
class UpsampleBEVNeck(BaseModule):
    """Fuse two encoder outputs and upsample (see the module docstring).

    Args:
        in_channels (Sequence[int]): Channels of the two inputs, in ``in_indices`` order.
        out_channels (int): Output channels (authors: 256).
        in_indices (Sequence[int]): The two encoder outputs fused; the second sets the
            size. Defaults to (-1, 0).
        scale_factor (int): Upsampling after the fusion (1: none). Defaults to 2.
        norm_cfg (dict): Defaults to BN.
        init_cfg (dict, optional): mmengine init config.
    """

    def __init__(self, in_channels: Sequence[int], out_channels: int,
                 in_indices: Sequence[int] = (-1, 0), scale_factor: int = 2,
                 norm_cfg: Optional[dict] = None, init_cfg: Optional[dict] = None) -> None:
        super().__init__(init_cfg=init_cfg)
        if len(in_indices) != 2 or len(in_channels) != 2:
            raise ValueError(f'UpsampleBEVNeck fuses two inputs; got in_indices {in_indices}, '
                             f'in_channels {in_channels}')
        norm_cfg = norm_cfg or dict(type='BN')
        self.in_indices = tuple(int(i) for i in in_indices)
        self.scale_factor = int(scale_factor)
        conv = dict(norm_cfg=norm_cfg, bias=False)
        self.fuse = nn.Sequential(
            ConvModule(sum(int(c) for c in in_channels), out_channels, 1, **conv),
            ConvModule(out_channels, out_channels, 3, padding=1, **conv))
        self.up_conv = (ConvModule(out_channels, out_channels, 3, padding=1, **conv)
                        if self.scale_factor > 1 else nn.Identity())

    def forward(self, feats: Sequence[Tensor]) -> List[Tensor]:
        """Encoder outputs -> a one-element list (B, out_channels, Y', X') (CenterHead takes
        a list of levels)."""
        coarse, fine = feats[self.in_indices[0]], feats[self.in_indices[1]]
        coarse = F.interpolate(coarse, size=fine.shape[-2:], mode='bilinear',
                               align_corners=True)
        x = self.fuse(torch.cat([coarse, fine], 1))
        if self.scale_factor > 1:
            x = F.interpolate(x, scale_factor=self.scale_factor, mode='bilinear',
                              align_corners=True)
        return [self.up_conv(x)]
