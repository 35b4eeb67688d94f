# PGD + AsyncDepth on SynthTown (Lyft layout): the baseline, the CPU depth branch
# (ResNet-18 + FPN 32 on the depth maps of 5 past traversals, mean-pooled, concatenated
# per level; head width 64 + 32) and the past traversals. PGD is mmdet3d's FCOSMono3D
# with PGDHead, so the model is AsyncDepthFCOSMono3D: only the head config differs from
# the FCOS3D pair.
_base_ = ['../pgd/pgd_r18-scratch_fpn_head-gn_1xb4-3000it_synthtown-lyft-mono3d.py',
          '../_base_/asyncdepth/depth-branch_scratch.py', '../_base_/asyncdepth/past-traversals.py']
model = dict(_base_.depth_branch, type='AsyncDepthFCOSMono3D')
train_dataloader = dict(dataset=dict(pipeline=_base_.load_train + _base_.past_train + _base_.aug_train + _base_.render + _base_.pack_train))
test_dataloader = val_dataloader = dict(dataset=dict(pipeline=_base_.load_test + _base_.past_test + _base_.aug_test + _base_.render + _base_.pack_test))
