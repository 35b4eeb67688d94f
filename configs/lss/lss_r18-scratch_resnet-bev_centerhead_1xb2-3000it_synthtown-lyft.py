# Baseline: camera-only Lift-Splat (ResNet-18 + FPN, random init; residual BEV encoder + CenterHead) on
# SynthTown (Lyft layout, six cameras), CPU-sized. Its AsyncDepth twin is
# configs/asyncdepth/lss-asyncdepth_<same name>.
_base_ = ['../_base_/models/lss_r18_scratch.py',
          '../_base_/datasets/synthtown-lyft-lss.py',
          '../_base_/schedules/adamw_iters.py']
model = dict(point_cloud_range={{_base_.point_cloud_range}})
