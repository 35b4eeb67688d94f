# Baseline: stock mmdet3d PGD (FCOSMono3D with PGDHead; ResNet-18 + FPN, random init) on
# SynthTown (Lyft layout), CPU-sized: the SynthTown data settings, the FCOS3D pipeline
# (PGD's own: resize 1.0, flip) and the CPU iteration schedule. Its AsyncDepth twin is
# configs/asyncdepth/pgd-asyncdepth_<same name>.
_base_ = ['../_base_/models/pgd_r18_scratch.py',
          '../_base_/datasets/synthtown-lyft-mono3d.py',
          '../_base_/schedules/adamw_iters.py']
model = dict(bbox_head=dict(num_classes={{_base_.num_classes}}))
