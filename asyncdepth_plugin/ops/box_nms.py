"""Class-aware BEV non-maximum suppression for CenterHead's decoded boxes.

- :func:`circle_nms`: greedy suppression by centre distance (CenterPoint's circle NMS, the
  rule of mmdet3d's numba ``circle_nms``), in torch on the boxes' device.
- :func:`scaled_rotate_nms`: rotated BEV NMS (mmdet3d's ``nms_bev``: mmcv's
  ``nms_rotated``, which has CPU and CUDA kernels) on footprints scaled per class before
  the overlap is measured (the authors scale pedestrians by 2.5, so that two detections of
  one person that do not overlap at their true size still suppress each other).
"""
from typing import Optional, Sequence

import torch
from mmdet3d.models.layers import nms_bev
from mmdet3d.structures import xywhr2xyxyr
from torch import Tensor

__all__ = ['circle_nms', 'scaled_rotate_nms']


def circle_nms(centers: Tensor, scores: Tensor, min_radius: float,
               post_max_size: Optional[int] = None) -> Tensor:
    """Indices of the boxes kept, best score first: a box is dropped when a kept box with a
    higher score has its centre within ``sqrt(min_radius)`` (squared xy distance <=
    ``min_radius``, CenterHead's ``min_radius`` convention).

    Args:
        centers (Tensor): (N, 2) BEV centres (m).
        scores (Tensor): (N,) scores.
        min_radius (float): Threshold on the SQUARED centre distance (m^2).
        post_max_size (int, optional): Keep at most this many.

    Returns:
        Tensor: (K,) int64 indices into the inputs, on their device.
    """
    if centers.shape[0] == 0:
        return torch.zeros(0, dtype=torch.long, device=centers.device)
    order = torch.argsort(scores, descending=True, stable=True)
    c = centers[order].float()
    close = (torch.cdist(c, c) ** 2 <= float(min_radius)).cpu()   # (N, N), one transfer
    suppressed = torch.zeros(len(order), dtype=torch.bool)
    keep = []
    for i in range(len(order)):
        if suppressed[i]:
            continue
        keep.append(i)
        suppressed |= close[i]
        if post_max_size is not None and len(keep) >= post_max_size:
            break
    return order[torch.as_tensor(keep, dtype=torch.long, device=order.device)]


def scaled_rotate_nms(bev: Tensor, scores: Tensor, labels: Tensor, scales: Sequence[float],
                      thresh: float, pre_max_size: Optional[int] = None,
                      post_max_size: Optional[int] = None) -> Tensor:
    """Rotated BEV NMS with each box's footprint scaled by its class's factor.

    Args:
        bev (Tensor): (N, 5) ``[x, y, x_size, y_size, yaw]`` (``LiDARInstance3DBoxes.bev``).
        scores (Tensor): (N,) scores.
        labels (Tensor): (N,) class index within the task, into ``scales``.
        scales (Sequence[float]): Footprint factor per class of the task (1: unscaled).
        thresh (float): IoU threshold.
        pre_max_size, post_max_size (int, optional): As mmdet3d's ``nms_bev``.

    Returns:
        Tensor: (K,) int64 indices into the inputs.
    """
    bev = bev.clone()
    factor = torch.as_tensor([float(s) for s in scales], dtype=bev.dtype,
                             device=bev.device)[labels.long()]
    bev[:, 2:4] *= factor[:, None]
    return nms_bev(xywhr2xyxyr(bev), scores, thresh, pre_max_size=pre_max_size,
                   post_max_size=post_max_size)
