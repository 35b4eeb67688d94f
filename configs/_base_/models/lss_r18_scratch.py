# Camera-only Lift-Splat (BEVFusion's camera branch from stock parts) sized for a CPU:
# ResNet-18 from random init + FPN 64 at stride 8, 59 depth bins of 1 m in [1, 60), 32 BEV
# channels on 0.8 m cells (downsampled x2 after pooling), SECOND + SECONDFPN, and the
# stock CenterHead (one task per class, velocity weight 0). The paper-scale settings are
# in ./lss_swin-t.py; the deviations here are for random init and a 2-core CPU
# (docs/experiments.md). Its AsyncDepth branch: asyncdepth_model below.
_base_ = ['./asyncdepth_branch.py']

cell_size = [0.8, 0.8]
bev_downsample = 2
bev_channels = 32
img_width = 64
lss_tasks = [dict(num_class=1, class_names=[c]) for c in
             ('car', 'truck', 'bus', 'bicycle', 'pedestrian')]

# The BEV grid (point_cloud_range, set by each leaf config from its dataset base, and
# cell_size) is owned by LSSDetector, which writes it into the view transform, the head's
# train_cfg / test_cfg and its bbox coder.
model = dict(
    type='LSSDetector',
    data_preprocessor=dict(type='AsyncDepthDataPreprocessor', mean=[123.675, 116.28, 103.53],
                           std=[58.395, 57.12, 57.375], bgr_to_rgb=True, pad_size_divisor=32),
    img_backbone=dict(type='mmdet.ResNet', depth=18, num_stages=4, out_indices=(1, 2, 3),
                      frozen_stages=-1, norm_cfg=dict(type='BN', requires_grad=True),
                      norm_eval=False, style='pytorch', init_cfg=None),
    img_neck=dict(type='mmdet.FPN', in_channels=[128, 256, 512], out_channels=img_width,
                  num_outs=3),
    img_feat_level=0, cell_size=cell_size, bev_out_stride=1,
    view_transform=dict(type='LSSViewTransform', in_channels=img_width,
                        out_channels=bev_channels, feat_stride=8,
                        dbound=(1.0, 60.0, 1.0), downsample=bev_downsample,
                        depth_loss_weight=1.0),
    bev_backbone=dict(type='SECOND', in_channels=bev_channels, out_channels=[32, 64, 128],
                      layer_nums=[2, 2, 2], layer_strides=[1, 2, 2],
                      norm_cfg=dict(type='BN', eps=1e-3, momentum=0.01),
                      conv_cfg=dict(type='Conv2d', bias=False)),
    bev_neck=dict(type='SECONDFPN', in_channels=[32, 64, 128], out_channels=[32, 32, 32],
                  upsample_strides=[1, 2, 4], norm_cfg=dict(type='BN', eps=1e-3, momentum=0.01),
                  upsample_cfg=dict(type='deconv', bias=False), use_conv_for_no_stride=True),
    bbox_head=dict(
        type='CenterHead', in_channels=96, tasks=lss_tasks,
        common_heads=dict(reg=(2, 2), height=(1, 2), dim=(3, 2), rot=(2, 2), vel=(2, 2)),
        share_conv_channel=64,
        bbox_coder=dict(type='CenterPointBBoxCoder', max_num=500, score_threshold=0.1,
                        code_size=9),
        separate_head=dict(type='SeparateHead', init_bias=-2.19, final_kernel=3),
        loss_cls=dict(type='mmdet.GaussianFocalLoss', reduction='mean'),
        loss_bbox=dict(type='mmdet.L1Loss', reduction='mean', loss_weight=0.25),
        norm_bbox=True),
    train_cfg=dict(dense_reg=1, gaussian_overlap=0.1, max_objs=500, min_radius=2,
                   # reg 2, height 1, dim 3, rot 2, vel 2: no velocity in Lyft / Ithaca365
                   code_weights=[1.0] * 8 + [0.0, 0.0]),
    test_cfg=dict(max_per_img=500, max_pool_nms=False, min_radius=[4, 12, 10, 1, 0.85],
                  score_threshold=0.1, nms_type='rotate',
                  pre_max_size=1000, post_max_size=83, nms_thr=0.2))

# The depth branch (./asyncdepth_branch.py) trained from random init (BN in train mode,
# metres / 50), fused at the image features' stride (8: the featurizer's first level)
# before the depth net, as the authors.
depth_featurizers = dict(
    learned=dict(backbone=dict(norm_eval=False), depth_encoding='scaled', depth_scale=50.0),
    downsample_average=dict(depth_encoding='scaled', depth_scale=50.0))
asyncdepth_model = dict(type='AsyncDepthLSSDetector',
                        depth_featurizer=depth_featurizers['learned'],
                        fusion=dict(type='FusionConcat', depth_levels=[0]))
