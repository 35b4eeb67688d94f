# Camera-only Lift-Splat sized for a 2-core CPU and random init: a delta on the paper
# settings (./lss_swin-t.py). ResNet-18 from random init (every stage and BN train) + FPN
# 64 at stride 8, 59 depth bins of 1 m in [1, 60), 32 BEV channels on 0.8 m cells
# (downsampled x2 after pooling), a small SECOND [32, 64, 128] + SECONDFPN back to the
# pooled grid (head at grid / 2). Its AsyncDepth branch:
# ../asyncdepth/depth-branch_scratch.py, as for the CPU FCOS3D configs.
_base_ = ['./lss_swin-t.py']

img_width = 64
bev_channels = 32
model = dict(
    img_backbone=dict(_delete_=True, type='mmdet.ResNet', depth=18, num_stages=4,
                      out_indices=(1, 2, 3), frozen_stages=-1,
                      norm_cfg=dict(type='BN', requires_grad=True), norm_eval=False,
                      style='pytorch', init_cfg=None),
    img_neck=dict(in_channels=[128, 256, 512], out_channels=img_width),
    cell_size=[0.8, 0.8], bev_out_stride=1,
    view_transform=dict(in_channels=img_width, out_channels=bev_channels,
                        dbound=(1.0, 60.0, 1.0)),
    bev_backbone=dict(in_channels=bev_channels, out_channels=[32, 64, 128],
                      layer_strides=[1, 2, 2]),
    bev_neck=dict(in_channels=[32, 64, 128], out_channels=[32, 32, 32],
                  upsample_strides=[1, 2, 4]),
    bbox_head=dict(in_channels=96))
