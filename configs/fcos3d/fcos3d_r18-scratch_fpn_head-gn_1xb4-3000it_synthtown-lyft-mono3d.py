# Baseline: stock FCOS3D (ResNet-18 + FPN, random init) on SynthTown (Lyft layout),
# CPU-sized. Its AsyncDepth twin is configs/asyncdepth/fcos3d-asyncdepth_<same name>.
_base_ = ['../_base_/models/fcos3d_r18_scratch.py',
          '../_base_/datasets/synthtown-lyft-mono3d.py',
          '../_base_/schedules/adamw_iters.py']
model = dict(bbox_head=dict(num_classes={{_base_.num_classes}}))
