"""A camera-only Lift-Splat (LSS) detector from stock parts (BEVFusion's camera branch).

Shape legend: B batch, N cameras, C channels, H x W final image, h x w image features,
Y x X BEV cells (rows y, columns x).

Data flow: images (B, N, 3, H, W) -> image backbone + neck (mmdet ResNet / SwinTransformer
+ FPN), one level at stride s -> [AsyncDepth: depth features concatenated here, before
the depth net] -> :class:`LSSViewTransform` (depth bins x context, frustum points in the
augmented LiDAR frame, summed into BEV cells) -> BEV backbone + neck (the authors':
:class:`ResidualBEVEncoder` + :class:`UpsampleBEVNeck`; or mmdet3d SECOND + SECONDFPN) ->
mmdet3d ``CenterHead``.

The BEV map is y-major, (B, C, Y, X) with row y and column x, which is CenterHead's layout
(heatmap (Y, X), index ``y * X + x``), so no transpose is needed (BEVFusion's own map is
x-major).

Velocity: mmdet3d 1.4's CenterHead always regresses velocity (its targets read box
dimensions 7-8 and its loss concatenates a ``vel`` head). Lyft and Ithaca365 boxes have
none, so the ground truth gets zero velocity for the head and the ``vel`` code weights
must be 0 (checked at construction): the velocity branch receives no gradient, and the
predicted boxes are returned without it (7 values, the datasets' boxes).
"""
from typing import List, Optional, Sequence

import numpy as np
import torch
from mmdet3d.models.detectors import Base3DDetector
from mmdet3d.registry import MODELS
from mmdet3d.structures import LiDARInstance3DBoxes
from mmengine.structures import InstanceData
from torch import nn

from ..structures import multiview_lidar2img
from .view_transform import full_precision

__all__ = ['LSSDetector', 'batch_lidar2img', 'batch_lidar2raw', 'drop_unused_fpn_outputs']


def drop_unused_fpn_outputs(neck: nn.Module, keep: Sequence[int]) -> int:
    """Replace the output convs of an mmdet ``FPN`` whose levels are never read by
    identities; returns how many were replaced.

    Lift-Splat reads one level of the image FPN (and of the depth branch's FPN): the other
    levels' 3x3 output convs (``fpn_convs.i``) would get no gradient, which DDP with
    ``find_unused_parameters=False`` (mmengine's default) refuses on the second
    iteration, and their outputs would be computed for nothing. The lateral convs all stay
    (the top-down pathway reads every level). A neck that is no FPN is left alone.
    """
    convs = getattr(neck, 'fpn_convs', None)
    if not isinstance(convs, nn.ModuleList):
        return 0
    keep = {int(k) % len(convs) for k in keep}
    dropped = 0
    for i in range(len(convs)):
        if i not in keep and not isinstance(convs[i], nn.Identity):
            convs[i] = nn.Identity()
            dropped += 1
    return dropped


def batch_lidar2img(metas: Sequence[dict], device: Optional[torch.device] = None,
                    dtype: torch.dtype = torch.float32) -> torch.Tensor:
    """(B, N, 4, 4) projections of the augmented LiDAR frame into the final images, from
    the packed metas (``structures.multiview_lidar2img`` per sample)."""
    return torch.as_tensor(np.stack([multiview_lidar2img(m) for m in metas]), dtype=dtype,
                           device=device)


def batch_lidar2raw(metas: Sequence[dict], device: Optional[torch.device] = None,
                    dtype: torch.dtype = torch.float32) -> torch.Tensor:
    """(B, N, 4, 4) projections of the augmented LiDAR frame into the RAW images (as
    loaded, before the image augmentation): :func:`batch_lidar2img` without the
    ``img_aug_matrix``."""
    out = []
    for m in metas:
        ori = m.get('ori_cam2img')
        out.append(multiview_lidar2img(dict(
            lidar2cam=m['lidar2cam'], cam2img=m['cam2img'] if ori is None else ori,
            lidar_aug_matrix=m.get('lidar_aug_matrix'), sample_idx=m.get('sample_idx'))))
    return torch.as_tensor(np.stack(out), dtype=dtype, device=device)


@MODELS.register_module()
class LSSDetector(Base3DDetector):
    """Camera-only Lift-Splat with a CenterHead.

    Args:
        img_backbone (dict): Image backbone (mmdet).
        img_neck (dict): Image neck (mmdet FPN); its ``out_channels`` feed the view
            transform.
        view_transform (dict): :class:`LSSViewTransform`; ``in_channels`` is the image
            neck's (AsyncDepth widens it).
        bev_backbone (dict): e.g. ``ResidualBEVEncoder`` or mmdet3d ``SECOND``.
        bev_neck (dict): e.g. ``UpsampleBEVNeck`` or mmdet3d ``SECONDFPN``.
        bbox_head (dict): mmdet3d ``CenterHead`` (``train_cfg`` / ``test_cfg`` are handed
            to it).
        img_feat_level (int): The image neck level the view transform reads (stride s).
        point_cloud_range (Sequence[float]): ``[x0, y0, z0, x1, y1, z1]`` of the BEV grid.
        cell_size (Sequence[float]): ``(dx, dy)`` metres per BEV cell before the view
            transform's downsampling.
        bev_out_stride (int): Stride of the BEV neck's output w.r.t. its input (1 when
            the neck upsamples back to the grid it received). The head's ``out_size_factor`` is the
            view transform's ``downsample`` times this.
        train_cfg, test_cfg (dict, optional): CenterHead's.

    The BEV grid is owned here: ``point_cloud_range`` and ``cell_size`` are written into
    the view transform, CenterHead's ``train_cfg`` (grid_size, voxel_size,
    point_cloud_range, out_size_factor), ``test_cfg`` (voxel_size, pc_range,
    out_size_factor) and its bbox coder (pc_range, voxel_size, out_size_factor), so one
    pair of values configures all of them; a differing explicit value raises.
        data_preprocessor (dict, optional): e.g. ``Det3DDataPreprocessor``.
        init_cfg (dict, optional): mmengine init config.
    """
    # AsyncDepthMixin: which config receives the fused width, and whose output is fused
    fused_input = ('view_transform', 'img_neck')

    def __init__(self, img_backbone: dict, img_neck: dict, view_transform: dict,
                 bev_backbone: dict, bev_neck: dict, bbox_head: dict,
                 img_feat_level: int = 0,
                 point_cloud_range: Sequence[float] = (-51.2, -51.2, -5.0, 51.2, 51.2, 3.0),
                 cell_size: Sequence[float] = (0.4, 0.4), bev_out_stride: int = 1,
                 train_cfg: Optional[dict] = None, test_cfg: Optional[dict] = None,
                 data_preprocessor: Optional[dict] = None, init_cfg: Optional[dict] = None):
        super().__init__(data_preprocessor=data_preprocessor, init_cfg=init_cfg)
        view_transform, bbox_head, train_cfg, test_cfg = _with_bev_grid(
            point_cloud_range, cell_size, bev_out_stride, view_transform, bbox_head,
            train_cfg, test_cfg)
        self.img_backbone = MODELS.build(img_backbone)
        self.img_neck = MODELS.build(img_neck)
        drop_unused_fpn_outputs(self.img_neck, [img_feat_level])
        self.view_transform = MODELS.build(view_transform)
        self.bev_backbone = MODELS.build(bev_backbone)
        self.bev_neck = MODELS.build(bev_neck)
        head = dict(bbox_head, train_cfg=train_cfg, test_cfg=test_cfg)
        _check_no_velocity(head)
        self.bbox_head = MODELS.build(head)
        self.img_feat_level = int(img_feat_level)
        self.train_cfg, self.test_cfg = train_cfg, test_cfg

    def extract_feat(self, batch_inputs_dict: dict) -> tuple:
        """Image features of every camera: a one-level tuple (B * N, C, h, w),
        camera-major (image b * N + n)."""
        imgs = batch_inputs_dict['imgs']
        if imgs.dim() != 5:
            raise ValueError(f'LSSDetector needs multi-view images (B, N, 3, H, W), got '
                             f'{tuple(imgs.shape)}: load them with '
                             "LoadMultiViewImageFromFiles and load_type='frame_based'")
        feats = self.img_neck(self.img_backbone(imgs.flatten(0, 1)))
        return (feats[self.img_feat_level], )

    def _bev_feats(self, batch_inputs_dict, batch_data_samples):
        img_feats = self.extract_feat(batch_inputs_dict)
        metas = [s.metainfo for s in batch_data_samples]
        lidar2img = batch_lidar2img(metas, device=img_feats[0].device)
        bev, depth = self.view_transform(img_feats[0], lidar2img)
        bev = self.bev_neck(self.bev_backbone(bev))
        return bev, depth, lidar2img

    def loss(self, batch_inputs_dict: dict, batch_data_samples: list) -> dict:
        bev, depth, lidar2img = self._bev_feats(batch_inputs_dict, batch_data_samples)
        losses = self.bbox_head.loss(bev, [_with_zero_velocity(s) for s in batch_data_samples])
        vt = self.view_transform
        if vt.depth_loss_weight > 0:
            points = batch_inputs_dict.get('points')
            if points is None:
                raise KeyError('LSS depth supervision needs the current LiDAR points: add '
                               "LoadPointsFromFile and pack 'points', or set "
                               'view_transform.depth_loss_weight=0')
            raw = None
            if vt.depth_target_raw_bounds:
                metas = [s.metainfo for s in batch_data_samples]
                raw = (batch_lidar2raw(metas, device=lidar2img.device),
                       [tuple(m['ori_shape'][:2]) for m in metas])
            target = vt.depth_targets(points, lidar2img, depth.shape[-2:], raw=raw)
            losses['loss_depth'] = vt.depth_loss(depth, target)
        return losses

    def predict(self, batch_inputs_dict: dict, batch_data_samples: list) -> list:
        bev, _, _ = self._bev_feats(batch_inputs_dict, batch_data_samples)
        outs = self.bbox_head(bev)
        with full_precision(bev[0].device):        # box decoding in fp32 under --amp
            outs = [[{k: v.float() for k, v in d.items()} for d in task] for task in outs]
            results = self.bbox_head.predict_by_feat(
                outs, [s.metainfo for s in batch_data_samples])
        out = []
        for r in results:
            boxes = r.bboxes_3d.tensor[:, :7]
            out.append(InstanceData(bboxes_3d=LiDARInstance3DBoxes(boxes, box_dim=7),
                                    scores_3d=r.scores_3d, labels_3d=r.labels_3d))
        return self.add_pred_to_datasample(batch_data_samples, out)

    def _forward(self, batch_inputs_dict: dict, batch_data_samples=None):
        bev, _, _ = self._bev_feats(batch_inputs_dict, batch_data_samples)
        return self.bbox_head(bev)


def _with_bev_grid(pc_range, cell_size, bev_out_stride, view_transform, bbox_head,
                   train_cfg, test_cfg):
    """The configs with the BEV grid written in (see LSSDetector)."""
    pcr = [float(v) for v in pc_range]
    cell = [float(v) for v in cell_size[:2]]
    if len(pcr) != 6 or pcr[3] <= pcr[0] or pcr[4] <= pcr[1] or min(cell) <= 0:
        raise ValueError(f'LSSDetector: point_cloud_range must be [x0, y0, z0, x1, y1, z1] '
                         f'with x1 > x0, y1 > y0 and cell_size positive; got {pc_range}, '
                         f'{cell_size}')
    grid = [int(round((pcr[3] - pcr[0]) / cell[0])), int(round((pcr[4] - pcr[1]) / cell[1])),
            1]
    factor = int(view_transform.get('downsample', 1)) * int(bev_out_stride)
    if grid[0] % factor or grid[1] % factor:
        raise ValueError(f'LSSDetector: the BEV grid {grid[:2]} is not divisible by the '
                         f'head stride {factor}')
    post = [pcr[0] - 10.0, pcr[1] - 10.0, -10.0, pcr[3] + 10.0, pcr[4] + 10.0, 10.0]
    vt = _own(dict(view_transform), 'view_transform', pc_range=pcr, cell_size=cell)
    coder = _own(dict(bbox_head.get('bbox_coder', {})), 'bbox_head.bbox_coder',
                 pc_range=pcr[:2], voxel_size=cell, out_size_factor=factor)
    coder.setdefault('post_center_range', post)
    head = dict(bbox_head, bbox_coder=coder)
    if train_cfg is not None:
        train_cfg = _own(dict(train_cfg), 'train_cfg', grid_size=grid,
                         voxel_size=cell + [pcr[5] - pcr[2]], point_cloud_range=pcr,
                         out_size_factor=factor)
    if test_cfg is not None:
        test_cfg = _own(dict(test_cfg), 'test_cfg', voxel_size=cell, pc_range=pcr[:2],
                        out_size_factor=factor)
        test_cfg.setdefault('post_center_limit_range', post)
    return vt, head, train_cfg, test_cfg


def _own(cfg, where, **values):
    for key, value in values.items():
        if key in cfg and cfg[key] is not None:
            given = cfg[key]
            same = (np.allclose(np.asarray(given, float), np.asarray(value, float))
                    if np.shape(given) == np.shape(value) else False)
            if not same:
                raise ValueError(f'LSSDetector: {where}.{key} is {given}, but the BEV grid '
                                 f'(point_cloud_range, cell_size) gives {value}; leave it '
                                 'unset')
        cfg[key] = value
    return cfg


def _with_zero_velocity(sample):
    """A shallow copy of the sample whose gt boxes carry (vx, vy) = 0 (CenterHead)."""
    gt = sample.gt_instances_3d
    boxes = gt.bboxes_3d
    t = boxes.tensor
    if t.shape[1] < 9:
        t = torch.cat([t[:, :7], t.new_zeros(t.shape[0], 2)], 1)
    new = sample.clone()
    new.gt_instances_3d = InstanceData(
        bboxes_3d=LiDARInstance3DBoxes(t, box_dim=9), labels_3d=gt.labels_3d)
    return new


def _check_no_velocity(head: dict) -> None:
    weights: Optional[List[float]] = (head.get('train_cfg') or {}).get('code_weights')
    if head.get('train_cfg') is not None and (weights is None or len(weights) != 10
                                              or any(weights[8:])):
        raise ValueError('LSSDetector: CenterHead code_weights must have 10 entries '
                         '(reg 2, height 1, dim 3, rot 2, vel 2) with the two velocity '
                         f'weights 0 (the datasets have no velocity); got {weights}')
