# Baseline: FCOS3D at the paper's settings (stage 1) on ithaca365 (no past traversals).
_base_ = ['../_base_/models/fcos3d_r101-caffe-dcn.py', '../_base_/datasets/ithaca365-mono3d.py',
          '../_base_/schedules/sgd_20e.py']
model = dict(bbox_head=dict(num_classes={{_base_.num_classes}}))
train_dataloader = dict(batch_size=4)   # 4 GPUs x 4 images, as the paper (lr 0.002 for 16)
