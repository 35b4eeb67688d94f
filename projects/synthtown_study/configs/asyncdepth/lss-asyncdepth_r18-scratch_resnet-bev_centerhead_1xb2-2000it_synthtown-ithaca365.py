# The study's Lift-Splat pair: its baseline
# + AsyncDepth: the compact depth branch (one half-width ResNet-18 on per-pixel
# statistics of the past depth maps, FPN 32), the past traversals of the library.
_base_ = ['../lss/lss_r18-scratch_resnet-bev_centerhead_1xb2-2000it_synthtown-ithaca365.py',
          '../../../../configs/_base_/asyncdepth/depth-branch_scratch.py',
          '../../../../configs/_base_/asyncdepth/past-traversals.py']
model = dict(_base_.depth_branch, type='AsyncDepthLSSDetector',
             fusion=_base_.lss_fusion,
             depth_featurizer=_base_.depth_featurizers['compact'])
# measured without the authors' range filter of the past points (the library's Lift-Splat
# configs have it now: point_range)
render = [dict(_base_.render[0], point_range=None)]
train_dataloader = dict(dataset=dict(pipeline=_base_.load_train + _base_.past_train + _base_.aug_train + render + _base_.pack_train))
test_dataloader = val_dataloader = dict(dataset=dict(pipeline=_base_.load_test + _base_.past_test + _base_.aug_test + render + _base_.pack_test))
