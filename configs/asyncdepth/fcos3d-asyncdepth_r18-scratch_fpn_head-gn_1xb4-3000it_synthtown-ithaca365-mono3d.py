# FCOS3D + AsyncDepth on SynthTown (Ithaca365 layout).
_base_ = ['../fcos3d/fcos3d_r18-scratch_fpn_head-gn_1xb4-3000it_synthtown-ithaca365-mono3d.py']
model = {{_base_.asyncdepth_model}}
train_dataloader = dict(dataset=dict(pipeline={{_base_.asyncdepth_train_pipeline}}))
test_dataloader = dict(dataset=dict(pipeline={{_base_.asyncdepth_test_pipeline}}))
val_dataloader = test_dataloader
