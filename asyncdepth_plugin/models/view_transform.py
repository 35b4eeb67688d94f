"""Lift-Splat view transform: image features -> a depth distribution per pixel -> frustum
points -> summed into BEV cells (Philion & Fidler; BEVFusion's camera branch).

Shape legend: B batch, N cameras, C_in image channels, D depth bins, C context (= BEV)
channels, h x w feature map (stride s of the final image), Y x X BEV cells.

Geometry (``asyncdepth_plugin/structures/projection.py``): each camera's ``lidar2img``
(``compose_lidar2img``: image augmentation, intrinsics, extrinsics and the inverse of the
scene augmentation) maps augmented-LiDAR points to ``[u z, v z, z, 1]`` of the final
image; the frustum point of feature pixel (i, j) at bin depth d is
``inv(lidar2img) @ [u d, v d, d, 1]`` with ``(u, v) = ((j + 0.5) s, (i + 0.5) s)``, the
pixel's centre (pixel j covers ``[j, j + 1)``).

Depth bins are ``arange(lo, hi, step)`` metres (default [1, 60) in 0.5 m: 118 bins, as
BEVFusion and the authors); the expected depth of a pixel is the softmax-weighted sum of
the bin depths.
"""
from typing import Optional, Sequence, Tuple

import torch
import torch.nn as nn
import torch.nn.functional as F
from mmdet3d.registry import MODELS
from mmengine.model import BaseModule

from ..ops import bev_cell_index, bev_pool, nearest_depth_per_cell, render_depth

__all__ = ['LSSViewTransform']


@MODELS.register_module()
class LSSViewTransform(BaseModule):
    """Lift (depth distribution x context), splat (BEV pooling), optional downsampling.

    Args:
        in_channels (int): C_in of the image features (image + depth branch when fused).
        out_channels (int): C, the BEV channels (authors: 80).
        feat_stride (int): s, stride of the image features in the final image (8).
        pc_range (Sequence[float]): ``[x0, y0, z0, x1, y1, z1]`` of the BEV grid.
        cell_size (Sequence[float]): ``(dx, dy)`` metres per BEV cell (authors: 0.4).
        dbound (Sequence[float]): ``(lo, hi, step)`` of the depth bins. Defaults to
            (1.0, 60.0, 0.5).
        downsample (int): 1, or 2 for a stride-2 conv block after pooling (BEVFusion's
            ``downsample=2``: the BEV map is then (Y / 2, X / 2)).
        depth_loss_weight (float): Weight of the depth supervision (0: none).
        depth_loss_beta (float): Smooth-L1 beta of the depth loss. Defaults to 1.
        init_cfg (dict, optional): mmengine init config.
    """

    def __init__(self, in_channels: int, out_channels: int, feat_stride: int,
                 pc_range: Sequence[float], cell_size: Sequence[float],
                 dbound: Sequence[float] = (1.0, 60.0, 0.5), downsample: int = 1,
                 depth_loss_weight: float = 1.0, depth_loss_beta: float = 1.0,
                 init_cfg: Optional[dict] = None):
        super().__init__(init_cfg=init_cfg)
        if downsample not in (1, 2):
            raise ValueError(f'downsample must be 1 or 2, got {downsample}')
        lo, hi, step = (float(v) for v in dbound)
        if not (0 < lo < hi and step > 0):
            raise ValueError(f'dbound must be (lo, hi, step) with 0 < lo < hi, got {dbound}')
        self.in_channels, self.out_channels = int(in_channels), int(out_channels)
        self.feat_stride = int(feat_stride)
        self.pc_range = [float(v) for v in pc_range]
        self.cell_size = [float(v) for v in cell_size[:2]]
        x0, y0, _, x1, y1, _ = self.pc_range
        self.grid_yx = (int(round((y1 - y0) / self.cell_size[1])),
                        int(round((x1 - x0) / self.cell_size[0])))
        self.register_buffer('bin_depths', torch.arange(lo, hi - 1e-6, step),
                             persistent=False)
        self.depth_range = (lo, hi)
        self.num_bins = int(self.bin_depths.numel())
        self.depth_net = nn.Conv2d(self.in_channels, self.num_bins + self.out_channels, 1)
        self.downsample = (nn.Sequential(
            nn.Conv2d(out_channels, out_channels, 3, padding=1, bias=False),
            nn.BatchNorm2d(out_channels), nn.ReLU(True),
            nn.Conv2d(out_channels, out_channels, 3, stride=2, padding=1, bias=False),
            nn.BatchNorm2d(out_channels), nn.ReLU(True))
            if downsample == 2 else nn.Identity())
        self.depth_loss_weight = float(depth_loss_weight)
        self.depth_loss_beta = float(depth_loss_beta)

    @property
    def bev_shape(self) -> Tuple[int, int]:
        """(Y, X) of the output BEV map (after the downsampling)."""
        f = 2 if isinstance(self.downsample, nn.Sequential) else 1
        return self.grid_yx[0] // f, self.grid_yx[1] // f

    def frustum(self, lidar2img: torch.Tensor, feat_hw: Tuple[int, int]) -> torch.Tensor:
        """(B, N, D, h, w, 3) frustum points in the (augmented) LiDAR frame.

        Args:
            lidar2img (Tensor): (B, N, 4, 4) projections into the final images.
            feat_hw (tuple[int, int]): (h, w) of the feature map.
        """
        h, w = feat_hw
        s = float(self.feat_stride)
        dev, dt = lidar2img.device, lidar2img.dtype
        v = (torch.arange(h, device=dev, dtype=dt) + 0.5) * s
        u = (torch.arange(w, device=dev, dtype=dt) + 0.5) * s
        d = self.bin_depths.to(dev, dt)
        dd, vv, uu = torch.meshgrid(d, v, u, indexing='ij')              # (D, h, w)
        pix = torch.stack([uu * dd, vv * dd, dd, torch.ones_like(dd)], -1)  # (D, h, w, 4)
        inv = torch.linalg.inv(lidar2img.double()).to(dt)                  # (B, N, 4, 4)
        pts = torch.einsum('bnij,dhwj->bndhwi', inv, pix)
        return pts[..., :3]

    def forward(self, feats: torch.Tensor,
                lidar2img: torch.Tensor) -> Tuple[torch.Tensor, torch.Tensor]:
        """BEV features and the per-pixel depth distribution.

        Args:
            feats (Tensor): (B * N, C_in, h, w) image features, camera-major.
            lidar2img (Tensor): (B, N, 4, 4).

        Returns:
            tuple[Tensor, Tensor]: (B, C, Y', X') BEV features and (B * N, D, h, w) depth
            probabilities.
        """
        b, n = lidar2img.shape[:2]
        if feats.shape[0] != b * n:
            raise ValueError(f'{feats.shape[0]} feature maps for {b} samples x {n} cameras')
        h, w = feats.shape[-2:]
        x = self.depth_net(feats)
        depth = x[:, :self.num_bins].softmax(1)                             # (BN, D, h, w)
        ctx = x[:, self.num_bins:]                                          # (BN, C, h, w)
        lifted = depth.unsqueeze(1) * ctx.unsqueeze(2)                      # (BN, C, D, h, w)
        lifted = lifted.permute(0, 2, 3, 4, 1).reshape(b, n * self.num_bins * h * w, -1)
        pts = self.frustum(lidar2img.to(feats.dtype), (h, w)).reshape(b, -1, 3)
        ix, iy, inside = bev_cell_index(pts, self.pc_range, self.cell_size)
        bidx = torch.arange(b, device=feats.device)[:, None].expand_as(ix)
        bev = bev_pool(lifted[inside], bidx[inside], ix[inside], iy[inside], b, self.grid_yx)
        return self.downsample(bev), depth

    def depth_targets(self, points: Sequence[torch.Tensor], lidar2img: torch.Tensor,
                      feat_hw: Tuple[int, int]) -> torch.Tensor:
        """(B * N, h, w) depth of the NEAREST current LiDAR point per feature pixel, -1
        where none: the scan rendered with ``reduce='nearest'`` into the (h * s, w * s)
        input, then ``nearest_depth_per_cell`` (s = ``feat_stride``).

        Args:
            points (Sequence[Tensor]): B clouds (P_b, >=3), augmented LiDAR frame.
            lidar2img (Tensor): (B, N, 4, 4) projections into the final images.
            feat_hw (tuple[int, int]): (h, w).
        """
        h, w = int(feat_hw[0]), int(feat_hw[1])
        img_hw = (h * self.feat_stride, w * self.feat_stride)
        out = [render_depth(p[:, :3].to(lidar2img.dtype), m, img_hw, reduce='nearest')
               for p, m in zip(points, lidar2img)]
        return nearest_depth_per_cell(torch.cat(out, 0), (h, w))

    def depth_loss(self, depth_probs: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        """Smooth-L1 between the expected depth and the target on valid pixels
        (``lo <= target < hi``); zero (with a graph) when no pixel is valid."""
        expected = (depth_probs * self.bin_depths.to(depth_probs)[None, :, None, None]).sum(1)
        valid = (target >= self.depth_range[0]) & (target < self.depth_range[1])
        if not valid.any():
            return expected.sum() * 0.0
        loss = F.smooth_l1_loss(expected[valid], target[valid], beta=self.depth_loss_beta)
        return loss * self.depth_loss_weight
