# FCOS3D + AsyncDepth stage 2 on ithaca365: its own stage 1 from that run's last
# checkpoint, fine-tuned as the baseline's stage 2.
_base_ = ['./fcos3d-asyncdepth_r101-caffe-dcn_fpn_head-gn_4xb4-20e_ithaca365-mono3d.py']
load_from = 'work_dirs/fcos3d-asyncdepth_r101-caffe-dcn_fpn_head-gn_4xb4-20e_ithaca365-mono3d/epoch_20.pth'
model = dict(train_cfg=dict(code_weight=[1.0] * 7))
optim_wrapper = dict(optimizer=dict(lr=0.001))
