# Lift-Splat + AsyncDepth on SynthTown (Lyft layout): the baseline with the CPU depth
# branch (ResNet-18 + FPN on the depth maps of 5 past traversals per camera, mean-pooled,
# its stride-8 level concatenated with the image features before the depth net).
_base_ = ['../lss/lss_r18-scratch_second_centerhead_1xb2-3000it_synthtown-lyft.py',
          '../_base_/asyncdepth/depth-branch_scratch.py', '../_base_/asyncdepth/past-traversals.py']
model = dict(_base_.depth_branch, type='AsyncDepthLSSDetector', fusion=_base_.lss_fusion)
train_dataloader = dict(dataset=dict(pipeline=_base_.load_train + _base_.past_train + _base_.aug_train + _base_.render + _base_.pack_train))
test_dataloader = val_dataloader = dict(dataset=dict(pipeline=_base_.load_test + _base_.past_test + _base_.aug_test + _base_.render + _base_.pack_test))
