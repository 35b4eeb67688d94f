# FCOS3D + AsyncDepth at the paper's settings on Ithaca365, stage 1.
_base_ = ['../fcos3d/fcos3d_r101-caffe-dcn_fpn_head-gn_4xb2-20e_ithaca365-mono3d.py']
model = {{_base_.asyncdepth_model}}
train_dataloader = dict(dataset=dict(pipeline={{_base_.asyncdepth_train_pipeline}}))
test_dataloader = dict(dataset=dict(pipeline={{_base_.asyncdepth_test_pipeline}}))
val_dataloader = test_dataloader
