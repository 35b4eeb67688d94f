# FCOS3D with a ResNet-18 image backbone trained from random init (the CPU-sized
# SynthTown configs).
# Deviations from the stock (pretrained, frozen) FCOS3D settings, each for random init on
# a CPU (docs/experiments.md):
# - every stage trains and BN runs in train mode with a learnable affine (frozen BN of a
#   random network is an identity for ever);
# - the head's last conv is a plain conv (mmcv's DCNv2 backward is 65 % of a CPU step);
# - the depth branch trains its BN too, and sees metres / 50 (raw metres, -1 to 90, are
#   the authors' input to a pretrained, norm-frozen ResNet; ../asyncdepth/depth-branch_scratch.py);
# - the image FPN and the head are 64 channels wide instead of 256 (halves the CPU step:
#   0.27 s instead of 0.55 s at 128 x 153, batch 4; docs/experiments.md);
# - the depth branch's levels are half the head's width (32), the paper's image : depth
#   ratio (256 : 128), in ../asyncdepth/depth-branch_scratch.py.
_base_ = ['mmdet3d::_base_/models/fcos3d.py']

head_width = 64
model = dict(
    data_preprocessor=dict(type='AsyncDepthDataPreprocessor', mean=[123.675, 116.28, 103.53],
                           std=[58.395, 57.12, 57.375], bgr_to_rgb=True, pad_size_divisor=32),
    backbone=dict(depth=18, style='pytorch', frozen_stages=-1,
                  norm_cfg=dict(type='BN', requires_grad=True), norm_eval=False,
                  init_cfg=None),
    neck=dict(in_channels=[64, 128, 256, 512], out_channels=head_width),
    bbox_head=dict(in_channels=head_width, feat_channels=head_width,
                   cls_branch=(head_width, ), dir_branch=(head_width, ),
                   attr_branch=(head_width, ), centerness_branch=(64, ),
                   bbox_code_size=7, pred_attrs=False, pred_velo=False,
                   group_reg_dims=(2, 1, 3, 1), reg_branch=((head_width, ), ) * 4,
                   bbox_coder=dict(type='FCOS3DBBoxCoder', code_size=7),
                   dcn_on_last_conv=False),
    train_cfg=dict(code_weight=[1.0, 1.0, 0.2, 1.0, 1.0, 1.0, 1.0]))
