"""Dense depth supervision of a detector's per-level features (beyond the paper).

Shape legend: B batch, C channels, Hp x Wp the padded image size, h_l x w_l level l.

Why: on SynthTown the FCOS3D head reads an object's depth from the past depth maps at
the object's own pixels, where the maps mostly show what stands behind it (each pixel
keeps its farthest past point, the paper's rule), even for a car parked in every past
drive; so AsyncDepth places near cars too far (SynthTown study report, "Why near cars
lose"). A dense target, the current LiDAR scan rendered into the image
(``RenderDepthTarget``, training only), tells the fused features what is at every pixel
NOW; the detector and its head are unchanged, and nothing of it runs at test time.

The target of a cell of level l is the NEAREST LiDAR depth among its pixels (the surface
in front wins); cells without a point are ignored. The loss is the L1 distance of log
depths, averaged over each level's valid cells, then over the levels.
"""
import math
from typing import Dict, List, Optional, Sequence

import torch
from mmdet3d.models.detectors import FCOSMono3D, SMOKEMono3D
from mmdet3d.registry import MODELS
from mmengine.model import BaseModule
from torch import Tensor, nn

from ..ops import nearest_depth_per_cell

__all__ = ['DenseDepthHead', 'DepthSupervisionMixin', 'DepthSupervisedFCOSMono3D',
           'DepthSupervisedSMOKEMono3D']


@MODELS.register_module()
class DenseDepthHead(BaseModule):
    """Predicts the log depth at every cell of every supervised level, with one small conv
    tower shared across levels (conv 3x3, ReLU, conv 1x1), for the loss only.

    Args:
        in_channels (int): Channels of the supervised features (for the AsyncDepth
            detectors, the fused width). None: the detector's head's ``in_channels``
            (``DepthSupervisionMixin`` fills it in).
        feat_channels (int): Width of the tower. Defaults to 64.
        levels (Sequence[int], optional): The supervised levels (indices into the
            features). None: all. Defaults to None.
        loss_weight (float): Weight of the loss. Defaults to 1.0.
        init_depth (float): The depth, in metres, that the untrained head predicts
            everywhere (the output bias is its log). Defaults to 20.0.
    """

    def __init__(self, in_channels: Optional[int] = None, feat_channels: int = 64,
                 levels: Optional[Sequence[int]] = None, loss_weight: float = 1.0,
                 init_depth: float = 20.0, init_cfg: Optional[dict] = None):
        super().__init__(init_cfg)
        if in_channels is None:
            raise ValueError('DenseDepthHead: in_channels is needed (DepthSupervisionMixin '
                             "sets it to the detector's head's)")
        if init_depth <= 0:
            raise ValueError(f'DenseDepthHead: init_depth must be > 0, got {init_depth}')
        self.levels = None if levels is None else tuple(int(i) for i in levels)
        self.loss_weight = float(loss_weight)
        self.tower = nn.Sequential(nn.Conv2d(in_channels, feat_channels, 3, padding=1),
                                   nn.ReLU(inplace=True), nn.Conv2d(feat_channels, 1, 1))
        self.init_log_depth = math.log(init_depth)

    def init_weights(self) -> None:
        super().init_weights()
        nn.init.normal_(self.tower[-1].weight, std=0.01)
        nn.init.constant_(self.tower[-1].bias, self.init_log_depth)

    def _chosen(self, feats: Sequence[Tensor]) -> List[Tensor]:
        if self.levels is None:
            return list(feats)
        bad = [i for i in self.levels if not -len(feats) <= i < len(feats)]
        if bad:
            raise IndexError(f'DenseDepthHead: levels {bad} out of range for '
                             f'{len(feats)} feature levels')
        return [feats[i] for i in self.levels]

    def forward(self, feats: Sequence[Tensor]) -> List[Tensor]:
        """(B, h_l, w_l) predicted log depths, one per supervised level."""
        return [self.tower(x)[:, 0] for x in self._chosen(feats)]

    def loss(self, feats: Sequence[Tensor], depth_target: Tensor) -> Dict[str, Tensor]:
        """``{'loss_dense_depth': ...}`` for the features and the (B, Hp, Wp) target maps
        (-1 where empty). A batch without any LiDAR point gives a zero loss that still
        reaches every parameter of the tower (so distributed training stays in step)."""
        per_level = []
        zero = None
        for pred in self(feats):
            target = nearest_depth_per_cell(depth_target.to(pred), pred.shape[-2:])
            valid = target > 0
            zero = pred.sum() * 0 if zero is None else zero + pred.sum() * 0
            if valid.any():
                per_level.append((pred[valid] - target[valid].log()).abs().mean())
        loss = torch.stack(per_level).mean() + zero if per_level else zero
        return {'loss_dense_depth': self.loss_weight * loss}


class DepthSupervisionMixin:
    """Mixin for single-stage image detectors (``extract_feat`` gives per-level features,
    ``bbox_head.loss(feats, samples)`` the losses: FCOS3D, SMOKE, and their AsyncDepth
    versions) that adds the dense depth loss of :class:`DenseDepthHead` on the features
    the head sees. Prediction is the base detector's, untouched.

    Args:
        depth_supervision (dict, optional): A DenseDepthHead config; ``in_channels``
            defaults to the head's (after AsyncDepth widened it to the fused width).
            None (the default): no dense depth loss, the detector as it is.
        **kwargs: The detector's own arguments.
    """

    def __init__(self, depth_supervision: Optional[dict] = None, **kwargs) -> None:
        super().__init__(**kwargs)
        if depth_supervision is None:
            self.depth_supervision = None
            return
        cfg = dict(depth_supervision)
        cfg.setdefault('type', 'DenseDepthHead')
        if cfg.get('in_channels') is None:
            head = getattr(self, 'bbox_head', None)
            if head is None or not hasattr(head, 'in_channels'):
                raise ValueError(f'{type(self).__name__}: set depth_supervision.in_channels '
                                 '(the detector has no bbox_head.in_channels to follow)')
            cfg['in_channels'] = head.in_channels
        self.depth_supervision = MODELS.build(cfg)

    def loss(self, batch_inputs_dict: dict, batch_data_samples: list) -> dict:
        if self.depth_supervision is None:
            return super().loss(batch_inputs_dict, batch_data_samples)
        target = batch_inputs_dict.get('depth_target')
        if target is None:
            raise KeyError('depth supervision needs the depth_target input: add '
                           "RenderDepthTarget before PackAsyncDepthInputs (keys + "
                           "'depth_target') to the training pipeline, or give the "
                           'shorthand depth_supervision, which does both')
        feats = self.extract_feat(batch_inputs_dict)
        losses = self.bbox_head.loss(feats, batch_data_samples)
        losses.update(self.depth_supervision.loss(feats, target))
        return losses


@MODELS.register_module()
class DepthSupervisedFCOSMono3D(DepthSupervisionMixin, FCOSMono3D):
    """The stock FCOS3D with the dense depth loss (the baseline of the depth-supervision
    ablation)."""


@MODELS.register_module()
class DepthSupervisedSMOKEMono3D(DepthSupervisionMixin, SMOKEMono3D):
    """The stock SMOKE with the dense depth loss."""
