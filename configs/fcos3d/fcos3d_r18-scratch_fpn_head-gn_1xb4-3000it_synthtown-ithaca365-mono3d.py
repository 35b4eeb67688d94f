# Baseline: stock FCOS3D (ResNet-18 + FPN, random init) on SynthTown (Ithaca365 layout,
# cam0 / accurate-localisation evaluation), CPU-sized.
_base_ = ['../_base_/models/fcos3d_r18_scratch.py',
          '../_base_/datasets/synthtown-ithaca365-mono3d.py',
          '../_base_/schedules/adamw_iters.py']
model = dict(bbox_head=dict(num_classes={{_base_.num_classes}}))
