"""A cheaper, order-invariant depth featurizer: summarise the traversals per pixel, then
run ONE small CNN (beyond the paper; the learned featurizer runs one ResNet per traversal).

Shape legend: B batch, T traversals, H x W input, S statistics channels (4; 4 s^2 with
space to depth), C channels, h_l x w_l level l.

Per pixel, over the real traversals (``mask``) whose map has a point there: the fraction
of traversals with a point, and the mean, min and max of their encoded depths
(:func:`~.depth_featurizer.encode_depth`; -1 where no traversal has a point). These are
symmetric in the traversals, so the output does not depend on their order, and a
masked traversal changes nothing. ``input_stride`` s > 1 max-pools each traversal's depth
map by s before the statistics: the farthest point of each s x s cell wins, the rule of
the depth maps themselves, so a pooled map is the map rendered at 1 / s resolution, and
the statistics run on s^2 times fewer pixels, but each cell keeps only its farthest
point. ``input_reduce='space_to_depth'`` instead computes the statistics at full
resolution and stacks each s x s cell's pixels as channels (``pixel_unshuffle``, 4 s^2 of
them): the CNN runs at 1 / s resolution and nothing is dropped. Use an FPN with
``start_level=0`` with either, so the levels keep the image's strides.
"""
from typing import Optional, Tuple

import torch
import torch.nn.functional as F
from mmdet3d.registry import MODELS
from mmengine.model import BaseModule

from .depth_featurizer import DEPTH_ENCODINGS, fold_views

__all__ = ['CompactDepthFeaturizer', 'traversal_statistics']

INPUT_REDUCTIONS = ('max_pool', 'space_to_depth')


def traversal_statistics(depth: torch.Tensor, mask: torch.Tensor, encoding: str = 'scaled',
                         depth_scale: float = 50.0) -> torch.Tensor:
    """Per-pixel statistics over the traversals.

    The encodings are monotonic, so the min and max are taken on the metres and only
    the (B, H, W) results are encoded; the (B, T, H, W) maps are read a few times, never
    encoded whole (3.3x faster at 384 x 800 than encoding them first).

    Args:
        depth (Tensor): (B, T, H, W) metres, <= 0 (-1) empty.
        mask (Tensor): (B, T) bool, real traversals.
        encoding (str): Depth encoding of the mean / min / max channels
            (:func:`~.depth_featurizer.encode_depth`).
        depth_scale (float): Its constant.

    Returns:
        Tensor: (B, 4, H, W): fraction of real traversals with a point, then mean, min
        and max encoded depth (-1 where no traversal has a point).
    """
    if encoding not in DEPTH_ENCODINGS:
        raise ValueError(f'depth encoding must be one of {DEPTH_ENCODINGS}, got {encoding!r}')
    mask = mask.bool()
    if not bool(mask.all()):
        depth = torch.where(mask[:, :, None, None], depth, torch.full_like(depth, -1.0))
    valid = depth > 0
    n = valid.sum(1)
    has = n > 0
    count = n.clamp(min=1).to(depth.dtype)
    near = torch.where(valid, depth, torch.full_like(depth, float('inf'))).amin(1)
    far = depth.amax(1)                                   # <= 0 where no point
    if encoding == 'inverse':                             # decreasing: min <-> max
        inv = torch.where(valid, depth_scale / depth.clamp(min=1e-6), torch.zeros_like(depth))
        mean, lo, hi = inv.sum(1) / count, depth_scale / far.clamp(min=1e-6), depth_scale / near
    else:
        scale = depth_scale if encoding == 'scaled' else 1.0
        mean = depth.clamp(min=0).sum(1) / (count * scale)
        lo, hi = near / scale, far / scale
    frac = n.to(depth.dtype) / mask.sum(1).clamp(min=1).to(depth.dtype)[:, None, None]
    empty = torch.full_like(frac, -1.0)
    return torch.stack([frac, torch.where(has, mean, empty), torch.where(has, lo, empty),
                        torch.where(has, hi, empty)], 1)


@MODELS.register_module()
class CompactDepthFeaturizer(BaseModule):
    """Traversal statistics -> one CNN (+ FPN): the same levels as DepthFeaturizer.

    Args:
        backbone (dict): An mmdet backbone whose ``in_channels`` is the statistics'
            channels: 4, or 4 * input_stride^2 with 'space_to_depth'. Default: ResNet-18
            at half width (base_channels 32).
        neck (dict): An mmdet neck. Default: FPN [32, 64, 128, 256] -> 128, start level 1,
            5 outputs (strides 8..128).
        input_stride (int): The CNN's input resolution is 1 / input_stride of the maps'.
            Defaults to 1.
        input_reduce (str): How, for input_stride > 1: 'max_pool' each traversal's map
            before the statistics, or 'space_to_depth' the full-resolution statistics.
            Defaults to 'max_pool'.
        depth_encoding (str): See :func:`encode_depth`. Defaults to 'scaled'.
        depth_scale (float): Its constant in metres. Defaults to 50.
        init_cfg (dict, optional): mmengine init config.

    Attributes:
        out_channels (int): Channels of every level (the neck's).
    """

    def __init__(self,
                 backbone: dict = dict(type='mmdet.ResNet', depth=18, in_channels=4,
                                       base_channels=32, num_stages=4,
                                       out_indices=(0, 1, 2, 3), style='pytorch',
                                       norm_eval=False,
                                       norm_cfg=dict(type='BN', requires_grad=True),
                                       init_cfg=None),
                 neck: dict = dict(type='mmdet.FPN', in_channels=[32, 64, 128, 256],
                                   out_channels=128, start_level=1,
                                   add_extra_convs='on_output', num_outs=5,
                                   relu_before_extra_convs=True),
                 input_stride: int = 1, input_reduce: str = 'max_pool',
                 depth_encoding: str = 'scaled', depth_scale: float = 50.0,
                 init_cfg: Optional[dict] = None):
        super().__init__(init_cfg=init_cfg)
        if depth_encoding not in DEPTH_ENCODINGS:
            raise ValueError(f'depth_encoding must be one of {DEPTH_ENCODINGS}, got '
                             f'{depth_encoding!r}')
        if int(input_stride) < 1:
            raise ValueError(f'input_stride must be >= 1, got {input_stride}')
        if input_reduce not in INPUT_REDUCTIONS:
            raise ValueError(f'input_reduce must be one of {INPUT_REDUCTIONS}, got '
                             f'{input_reduce!r}')
        self.input_stride, self.input_reduce = int(input_stride), input_reduce
        stats_channels = 4 * self.input_stride ** 2 if (
            input_reduce == 'space_to_depth') else 4
        if backbone.get('in_channels', 3) != stats_channels:
            raise ValueError(f'the backbone takes in_channels={backbone.get("in_channels", 3)}'
                             f' but the statistics have {stats_channels} channels '
                             f'(input_stride={self.input_stride}, input_reduce='
                             f'{input_reduce!r}); set backbone.in_channels={stats_channels}')
        self.backbone = MODELS.build(backbone)
        self.neck = MODELS.build(neck)
        self.out_channels = int(neck['out_channels'])
        self.depth_encoding, self.depth_scale = depth_encoding, float(depth_scale)

    def statistics(self, depth: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        """The CNN's input: (B, T, H, W) metres and (B, T) mask -> (B, S, H', W') with
        H' = ceil(H / input_stride), W' likewise, and S = 4 (4 * input_stride^2 for
        'space_to_depth': channel s^2 * k + s * i + j is statistic k of pixel (i, j) of
        its s x s cell)."""
        s = self.input_stride
        if s > 1 and self.input_reduce == 'max_pool':
            depth = F.max_pool2d(depth, s, s, ceil_mode=True)
        elif s > 1:                           # pad with empty pixels to whole cells
            pad_h, pad_w = -depth.shape[-2] % s, -depth.shape[-1] % s
            depth = F.pad(depth, (0, pad_w, 0, pad_h), value=-1.0)
        stats = traversal_statistics(depth, mask, self.depth_encoding, self.depth_scale)
        if s > 1 and self.input_reduce == 'space_to_depth':
            stats = F.pixel_unshuffle(stats, s)
        return stats

    def forward(self, depth: torch.Tensor, mask: torch.Tensor) -> Tuple[torch.Tensor, ...]:
        """Args: depth (B, T, H, W) or (B, N, T, H, W) metres, mask (B, T) or (B, N, T)
        bool. Returns: per level (B, C, h_l, w_l) (multi-view: B * N images)."""
        depth, mask = fold_views(depth, mask)
        return tuple(self.neck(self.backbone(self.statistics(depth, mask))))
