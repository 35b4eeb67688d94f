# FCOS3D + AsyncDepth on SynthTown (Lyft layout): the baseline with the depth branch
# (ResNet-18 + FPN on the depth maps of 5 past traversals, mean-pooled, concatenated
# per level; head width 64 + 128).
_base_ = ['../fcos3d/fcos3d_r18-scratch_fpn_head-gn_1xb4-3000it_synthtown-lyft-mono3d.py']
model = {{_base_.asyncdepth_model}}
train_dataloader = dict(dataset=dict(pipeline={{_base_.asyncdepth_train_pipeline}}))
test_dataloader = dict(dataset=dict(pipeline={{_base_.asyncdepth_test_pipeline}}))
val_dataloader = test_dataloader
