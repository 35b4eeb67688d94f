# Baseline FCOS3D stage 2 on lyft-resplit (the authors' fine-tuning): its stage 1 from that
# run's last checkpoint, every code weight 1, lr 0.001, 20 epochs.
_base_ = ['./fcos3d_r101-caffe-dcn_fpn_head-gn_4xb4-20e_lyft-resplit-mono3d.py']
load_from = 'work_dirs/fcos3d_r101-caffe-dcn_fpn_head-gn_4xb4-20e_lyft-resplit-mono3d/epoch_20.pth'
model = dict(train_cfg=dict(code_weight=[1.0] * 7))           # stage 1: 0.2 on the depth
optim_wrapper = dict(optimizer=dict(lr=0.001))
