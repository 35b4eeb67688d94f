"""Seconds per Lift-Splat training step of a config on a fixed synthetic batch (2 frames x
6 level ring cameras at 96 x 128, 2 boxes, 4000 LiDAR points; forward, backward, AdamW).

    python -m projects.synthtown_study.synthtown_study.lss_step_timing CONFIG [STEPS]

For comparing two configs in one session (e.g. a checkout's config before and after a
change); the first step is not counted. Figures, not a test.
"""
import argparse
import time
from typing import List, Optional

import numpy as np
import torch
from mmdet3d.registry import MODELS
from mmdet3d.structures import Det3DDataSample, LiDARInstance3DBoxes
from mmdet3d.utils import register_all_modules
from mmengine.config import Config
from mmengine.structures import InstanceData

import asyncdepth_plugin  # noqa: F401
from asyncdepth_plugin.models import lss_detector

__all__ = ['time_lss_step', 'main']


def time_lss_step(config: str, steps: int = 3) -> List[float]:
    """Seconds of each training step (the first, warm-up, included) of ``config``'s model.

    Prints the head's map size and the median and minimum of the timed steps.
    """
    register_all_modules()
    torch.manual_seed(0)
    cfg = Config.fromfile(config)
    model = MODELS.build(cfg.model).train()
    B, N, H, W = 2, 6, 96, 128
    k = np.array([[60.0, 0, W / 2, 0], [0, 60, H / 2, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
    base = np.array([[0.0, -1, 0, 0], [0, 0, -1, 0], [1, 0, 0, 0], [0, 0, 0, 1]])
    mats = []
    for i in range(N):
        a = np.deg2rad(360 / N * i)
        rz = np.eye(4)
        rz[:2, :2] = [[np.cos(a), np.sin(a)], [-np.sin(a), np.cos(a)]]
        mats.append(k @ base @ rz)
    l2i = torch.tensor(np.stack(mats), dtype=torch.float32)[None].repeat(B, 1, 1, 1)
    # the projections of the ring, in place of the packed metas' calibration
    real = lss_detector.batch_lidar2img
    lss_detector.batch_lidar2img = lambda metas, device=None, dtype=torch.float32: l2i
    num_tasks = len(cfg.model.bbox_head.tasks)
    samples = []
    for _ in range(B):
        s = Det3DDataSample(metainfo=dict(box_type_3d=LiDARInstance3DBoxes))
        boxes = torch.tensor([[10.3, 3.1, -1, 4, 2, 1.5, 0.3], [-8.2, 5.5, -1, 0.6, 0.6, 1.7, 0.0]])
        s.gt_instances_3d = InstanceData(bboxes_3d=LiDARInstance3DBoxes(boxes),
                                         labels_3d=torch.tensor([0, num_tasks - 1]))
        samples.append(s)
    inputs = dict(imgs=torch.randn(B, N, 3, H, W),
                  points=[torch.randn(4000, 3) * torch.tensor([20.0, 20, 1]) for _ in range(B)])
    opt = torch.optim.AdamW(model.parameters(), 1e-4)
    times = []
    for _ in range(steps + 1):
        t = time.perf_counter()
        losses = model.loss(inputs, samples)
        loss = sum(v if torch.is_tensor(v) else sum(v) for v in losses.values())
        opt.zero_grad()
        loss.backward()
        opt.step()
        times.append(time.perf_counter() - t)
    print(f'{config}: head map {model.view_transform.bev_shape}, out_size_factor '
          f'{model.bbox_head.train_cfg["out_size_factor"]}; step median '
          f'{np.median(times[1:]):.3f} s, min {np.min(times[1:]):.3f} s over {steps}')
    lss_detector.batch_lidar2img = real
    return times


def main(argv: Optional[List[str]] = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('config')
    p.add_argument('steps', nargs='?', type=int, default=3)
    a = p.parse_args(argv)
    time_lss_step(a.config, a.steps)


if __name__ == '__main__':
    main()
