# FCOS3D + AsyncDepth at the paper's settings on Ithaca365, stage 1: the baseline with
# the authors' depth branch (its BN affine frozen, as their Ithaca365 FCOS3D config) and
# the past traversals.
_base_ = ['../fcos3d/fcos3d_r101-caffe-dcn_fpn_head-gn_4xb4-20e_ithaca365-mono3d.py',
          '../_base_/asyncdepth/depth-branch_bn-frozen.py', '../_base_/asyncdepth/past-traversals.py']
model = dict(_base_.depth_branch, type='AsyncDepthFCOSMono3D')
# training draws its traversals among the 10 best-ranked, as the authors' Ithaca365
# configs (LimitOrPadTraversals use_only_first_n=10)
past_train = [dict(_base_.past_train[0], top_k=10), _base_.past_train[1]]
train_dataloader = dict(dataset=dict(pipeline=_base_.load_train + past_train + _base_.aug_train + _base_.render + _base_.pack_train))
test_dataloader = val_dataloader = dict(dataset=dict(pipeline=_base_.load_test + _base_.past_test + _base_.aug_test + _base_.render + _base_.pack_test))
