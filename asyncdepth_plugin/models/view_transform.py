"""Lift-Splat view transform: image features -> a depth distribution per pixel -> frustum
points -> summed into BEV cells (Philion & Fidler; BEVFusion's camera branch).

Shape legend: B batch, N cameras, C_in image channels, D depth bins, C context (= BEV)
channels, h x w feature map (stride s of the final image), Y x X BEV cells.

Geometry (``asyncdepth_plugin/structures/projection.py``): each camera's ``lidar2img``
(``compose_lidar2img``: image augmentation, intrinsics, extrinsics and the inverse of the
scene augmentation) maps augmented-LiDAR points to ``[u z, v z, z, 1]`` of the final
image; the frustum point of feature pixel (i, j) at bin depth d is
``inv(lidar2img) @ [u d, v d, d, 1]``. ``pixel_positions='centres'``: ``(u, v) =
((j + 0.5) s, (i + 0.5) s)``, the feature pixel's centre (pixel j covers ``[j, j + 1)``);
``'linspace'`` (the authors'): ``u = linspace(0, W - 1, w)[j]``, ``v`` likewise, W = w s.

Depth bins are ``arange(lo, hi, step)`` metres (default [1, 60) in 0.5 m: 118 bins, as
BEVFusion and the authors); the expected depth of a pixel is the softmax-weighted sum of
the bin depths.
"""
from contextlib import contextmanager
from typing import Iterator, Optional, Sequence, Tuple

import torch
import torch.nn as nn
import torch.nn.functional as F
from mmdet3d.registry import MODELS
from mmengine.model import BaseModule

from ..ops import bev_cell_index, bev_pool, nearest_depth_per_cell, render_depth

__all__ = ['LSSViewTransform', 'full_precision', 'raw_image_mask', 'PIXEL_POSITIONS']

PIXEL_POSITIONS = ('centres', 'linspace')


def raw_image_mask(points: torch.Tensor, lidar2raw: torch.Tensor,
                   raw_hw: Tuple[int, int]) -> torch.Tensor:
    """(N, P) whether each point lies in front of camera n and projects inside its raw
    image ``[0, W0) x [0, H0)`` (the authors' ``raw_image_size`` test).

    Args:
        points (Tensor): (P, 3) augmented-LiDAR points.
        lidar2raw (Tensor): (N, 4, 4) projections into the raw (un-augmented) images.
        raw_hw (tuple[int, int]): (H0, W0).
    """
    hom = torch.cat([points, points.new_ones(points.shape[0], 1)], 1)
    q = torch.einsum('nij,pj->npi', lidar2raw, hom)                   # (N, P, 4)
    z = q[..., 2]
    u = q[..., 0] / z.clamp(min=1e-5)
    v = q[..., 1] / z.clamp(min=1e-5)
    h0, w0 = float(raw_hw[0]), float(raw_hw[1])
    return (z > 0) & (u >= 0) & (u < w0) & (v >= 0) & (v < h0)


@contextmanager
def full_precision(device: torch.device) -> Iterator[None]:
    """A region where autocast (``--amp``) is off on ``device``: the geometry (frustum
    points, their BEV cells, depth rendering, box decoding) runs in the dtype of its
    inputs, which the callers keep fp32. Under bf16 a frustum point 50 m away has a
    resolution of 0.25 m, and 5.6 % of the in-range points of a 384 x 800 image land in
    another 0.4 m cell than in fp32."""
    with torch.autocast(device_type=torch.device(device).type, enabled=False):
        yield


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
        downsample (int): 1, or 2 for the authors' block after pooling (3x3 conv, 3x3
            stride-2 conv, 3x3 conv, each with BN + ReLU: the BEV map is then
            (Y / 2, X / 2)).
        zbound (Sequence[float], optional): ``(z0, z1)`` of the frustum points pooled
            (authors: (-10, 10)); None: the z range of ``pc_range``.
        depth_loss_weight (float): Weight of the depth supervision (0: none).
        depth_loss_beta (float): Smooth-L1 beta of the depth loss. Defaults to 1.
        pixel_positions (str): Where the frustum's rays leave the image: 'centres' (each
            feature pixel's centre) or 'linspace' (the authors': ``linspace(0, W - 1, w)``,
            so the last column sits at the image's last pixel). Defaults to 'centres'.
        depth_target_raw_bounds (bool): Supervise depth only with the current points that
            project inside the RAW (un-augmented) image, as the authors (their
            ``raw_image_size`` mask): no target where the augmented image shows padding or
            the rotation's black corners. The detector passes the raw projections
            (``depth_targets(raw=...)``). Defaults to False.
        init_cfg (dict, optional): mmengine init config.
    """

    def __init__(self, in_channels: int, out_channels: int, feat_stride: int,
                 pc_range: Sequence[float], cell_size: Sequence[float],
                 dbound: Sequence[float] = (1.0, 60.0, 0.5), downsample: int = 1,
                 depth_loss_weight: float = 1.0, depth_loss_beta: float = 1.0,
                 zbound: Optional[Sequence[float]] = None, pixel_positions: str = 'centres',
                 depth_target_raw_bounds: bool = False, init_cfg: Optional[dict] = None):
        super().__init__(init_cfg=init_cfg)
        if downsample not in (1, 2):
            raise ValueError(f'downsample must be 1 or 2, got {downsample}')
        if pixel_positions not in PIXEL_POSITIONS:
            raise ValueError(f'pixel_positions must be one of {PIXEL_POSITIONS}, got '
                             f'{pixel_positions!r}')
        self.pixel_positions = pixel_positions
        self.depth_target_raw_bounds = bool(depth_target_raw_bounds)
        lo, hi, step = (float(v) for v in dbound)
        if not (0 < lo < hi and step > 0):
            raise ValueError(f'dbound must be (lo, hi, step) with 0 < lo < hi, got {dbound}')
        self.in_channels, self.out_channels = int(in_channels), int(out_channels)
        self.feat_stride = int(feat_stride)
        self.pc_range = [float(v) for v in pc_range]
        self.cell_size = [float(v) for v in cell_size[:2]]
        x0, y0, z0, x1, y1, z1 = self.pc_range
        if zbound is not None:
            z0, z1 = (float(v) for v in zbound[:2])
            if z1 <= z0:
                raise ValueError(f'zbound must be (z0, z1) with z1 > z0, got {zbound}')
        # the range the frustum points are pooled from: the grid's x / y, the zbound's z
        self.pool_range = [x0, y0, z0, x1, y1, z1]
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
            nn.BatchNorm2d(out_channels), nn.ReLU(True),
            nn.Conv2d(out_channels, out_channels, 3, padding=1, bias=False),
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
        if self.pixel_positions == 'linspace':
            v = torch.linspace(0, h * s - 1, h, device=dev, dtype=dt)
            u = torch.linspace(0, w * s - 1, w, device=dev, dtype=dt)
        else:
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
        with full_precision(feats.device):
            # fp32 splat: the lifted features, the frustum and the cell sums
            lifted = depth.float().unsqueeze(1) * ctx.float().unsqueeze(2)  # (BN, C, D, h, w)
            lifted = lifted.permute(0, 2, 3, 4, 1).reshape(b, n * self.num_bins * h * w, -1)
            ix, iy, inside = self.frustum_cells(lidar2img, (h, w))
            bidx = torch.arange(b, device=feats.device)[:, None].expand_as(ix)
            bev = bev_pool(lifted[inside], bidx[inside], ix[inside], iy[inside], b,
                           self.grid_yx)
        return self.downsample(bev), depth

    def frustum_cells(self, lidar2img: torch.Tensor,
                      feat_hw: Tuple[int, int]) -> Tuple[torch.Tensor, torch.Tensor,
                                                         torch.Tensor]:
        """(B, N * D * h * w) x / y BEV cells of the frustum points and their inside-mask,
        computed in fp32 whatever the autocast state.

        Args:
            lidar2img (Tensor): (B, N, 4, 4) projections into the final images.
            feat_hw (tuple[int, int]): (h, w) of the feature map.
        """
        with full_precision(lidar2img.device):
            b = lidar2img.shape[0]
            pts = self.frustum(lidar2img.float(), feat_hw).reshape(b, -1, 3)
            return bev_cell_index(pts, self.pool_range, self.cell_size)

    def depth_targets(self, points: Sequence[torch.Tensor], lidar2img: torch.Tensor,
                      feat_hw: Tuple[int, int],
                      raw: Optional[Tuple[torch.Tensor, Sequence[Tuple[int, int]]]] = None
                      ) -> torch.Tensor:
        """(B * N, h, w) depth of the NEAREST current LiDAR point per feature pixel, -1
        where none: the scan rendered with ``reduce='nearest'`` into the (h * s, w * s)
        input, then ``nearest_depth_per_cell`` (s = ``feat_stride``).

        Args:
            points (Sequence[Tensor]): B clouds (P_b, >=3), augmented LiDAR frame.
            lidar2img (Tensor): (B, N, 4, 4) projections into the final images.
            feat_hw (tuple[int, int]): (h, w).
            raw (tuple, optional): ``(lidar2raw, raw_hw)``: (B, N, 4, 4) projections of
                the augmented LiDAR frame into the RAW images and their B (H0, W0); with
                ``depth_target_raw_bounds``, a camera's target keeps only the points in
                front of it that land inside its raw image.
        """
        h, w = int(feat_hw[0]), int(feat_hw[1])
        img_hw = (h * self.feat_stride, w * self.feat_stride)
        if self.depth_target_raw_bounds and raw is None:
            raise ValueError('LSSViewTransform: depth_target_raw_bounds needs the raw '
                             'projections (depth_targets(raw=(lidar2raw, raw_hw)))')
        with full_precision(lidar2img.device):
            out = []
            for b, (p, m) in enumerate(zip(points, lidar2img)):
                p = p[:, :3].float()
                if not self.depth_target_raw_bounds:
                    out.append(render_depth(p, m.float(), img_hw, reduce='nearest'))
                    continue
                inside = raw_image_mask(p, raw[0][b].float(), raw[1][b])   # (N, P)
                out.append(torch.cat([render_depth(p[inside[n]], m[n:n + 1].float(), img_hw,
                                                   reduce='nearest')
                                      for n in range(m.shape[0])], 0))
            return nearest_depth_per_cell(torch.cat(out, 0), (h, w))

    def depth_loss(self, depth_probs: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        """Smooth-L1 between the expected depth and the target on valid pixels
        (``lo <= target < hi``); zero (with a graph) when no pixel is valid."""
        with full_precision(depth_probs.device):
            probs = depth_probs.float()
            expected = (probs * self.bin_depths.to(probs)[None, :, None, None]).sum(1)
        valid = (target >= self.depth_range[0]) & (target < self.depth_range[1])
        if not valid.any():
            return expected.sum() * 0.0
        loss = F.smooth_l1_loss(expected[valid], target[valid], beta=self.depth_loss_beta)
        return loss * self.depth_loss_weight
