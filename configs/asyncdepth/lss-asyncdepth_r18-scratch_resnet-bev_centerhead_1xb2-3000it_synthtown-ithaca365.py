# Lift-Splat + AsyncDepth on SynthTown (Ithaca365 layout): the baseline with the CPU
# depth branch, fused before the depth net.
_base_ = ['../lss/lss_r18-scratch_resnet-bev_centerhead_1xb2-3000it_synthtown-ithaca365.py',
          '../_base_/asyncdepth/depth-branch_scratch.py', '../_base_/asyncdepth/past-traversals.py']
model = dict(_base_.depth_branch, type='AsyncDepthLSSDetector', fusion=_base_.lss_fusion)
# the authors' PointsRangeFilter on the past points before rendering: inside the
# point-cloud range (z in (-5, 3) m), in the augmented LiDAR frame
render = [dict(_base_.render[0], point_range=_base_.point_cloud_range)]
train_dataloader = dict(dataset=dict(pipeline=_base_.load_train + _base_.past_train + _base_.aug_train + render + _base_.pack_train))
test_dataloader = val_dataloader = dict(dataset=dict(pipeline=_base_.load_test + _base_.past_test + _base_.aug_test + render + _base_.pack_test))
