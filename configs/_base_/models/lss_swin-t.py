# Camera-only Lift-Splat at the authors' settings (the camera branch of their BEVFusion
# fork, built from stock parts): Swin-T (out 1-3) + FPN [192, 384, 768] -> 256 at stride 8
# (stock mmdet FPN, level 0, in place of BEVFusion's GeneralizedLSSFPN), 118 depth bins
# [1, 60) step 0.5, frustum points pooled from z in [-10, 10) m into 80 BEV channels on
# 0.4 m cells, their 3-conv stride-2 block, the residual BEV encoder [2 x 128 s2,
# 2 x 256 s2, 2 x 512 s1] (mmdet BasicBlocks) and their upsampling neck (the last and the
# first stage fused, x2 up, 256 channels): the head on 0.8 m cells, a 128 x 128 heatmap on
# Lyft (64 x 64 on Ithaca365). CenterHead (stock): shared conv 64, reg 2 / height 1 /
# dim 3 / rot 2 (velocity weight 0: CenterHead 1.4 always has a vel branch), focal + L1
# (0.25), gaussian overlap 0.1, min radius 2, 500 objects; test score 0.1, pre 1000,
# post 83, NMS 0.2; the authors' NMS per class (ClassNMSCenterHead: circle for cars,
# centres within 2 m; rotated for the others, pedestrians' footprints x 2.5). Depth
# supervision: the current keyframe LiDAR at feature resolution (nearest point), smooth-L1
# (beta 1), weight 1. Where and why this differs from the authors' code:
# docs/experiments.md, "Lift-Splat: the authors' settings and ours".
# Pretrained Swin-T (the authors': nuImages): a LOCAL checkpoint, model.img_backbone.init_cfg
# = dict(type='Pretrained', checkpoint=PATH); nothing is downloaded. Training refuses to
# start from random weights unless allow_random_init = True (RequirePretrainedHook).
allow_random_init = False
custom_hooks = [dict(type='RequirePretrainedHook', backbone_key='img_backbone')]
lss_tasks = [dict(num_class=1, class_names=[c]) for c in
             ('car', 'truck', 'bus', 'bicycle', 'pedestrian')]
model = dict(
    type='LSSDetector',
    data_preprocessor=dict(type='AsyncDepthDataPreprocessor', mean=[123.675, 116.28, 103.53],
                           std=[58.395, 57.12, 57.375], bgr_to_rgb=True, pad_size_divisor=32),
    img_backbone=dict(type='mmdet.SwinTransformer', embed_dims=96, depths=[2, 2, 6, 2],
                      num_heads=[3, 6, 12, 24], window_size=7, mlp_ratio=4, qkv_bias=True,
                      drop_rate=0.0, attn_drop_rate=0.0, drop_path_rate=0.2, patch_norm=True,
                      out_indices=[1, 2, 3], with_cp=False, convert_weights=True,
                      init_cfg=None),
    img_neck=dict(type='mmdet.FPN', in_channels=[192, 384, 768], out_channels=256,
                  num_outs=3),
    img_feat_level=0,
    # the BEV grid: written by LSSDetector into the view transform, head and coder
    point_cloud_range=[-51.2, -51.2, -5.0, 51.2, 51.2, 3.0], cell_size=[0.4, 0.4],
    bev_out_stride=1,
    view_transform=dict(type='LSSViewTransform', in_channels=256, out_channels=80,
                        feat_stride=8, dbound=(1.0, 60.0, 0.5), zbound=(-10.0, 10.0),
                        downsample=2, depth_loss_weight=1.0, depth_loss_beta=1.0,
                        # the authors' frustum columns (linspace(0, W - 1, w)) and depth
                        # targets only from points inside the raw image
                        pixel_positions='linspace', depth_target_raw_bounds=True),
    bev_backbone=dict(type='ResidualBEVEncoder', in_channels=80,
                      blocks=[(2, 128, 2), (2, 256, 2), (2, 512, 1)]),
    bev_neck=dict(type='UpsampleBEVNeck', in_channels=[512, 128], out_channels=256,
                  in_indices=(-1, 0), scale_factor=2),
    bbox_head=dict(
        type='ClassNMSCenterHead', in_channels=256, tasks=lss_tasks,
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
                  score_threshold=0.1, nms_type='rotate', pre_max_size=1000,
                  post_max_size=83, nms_thr=0.2,
                  # the authors' rule per class (centerhead_5c/default.yaml): circle NMS
                  # for cars (squared centre distance <= 4 m^2), rotated NMS with the
                  # footprint x 2.5 for pedestrians; the other classes: rotated, unscaled
                  class_nms=dict(car=dict(type='circle', min_radius=4.0),
                                 pedestrian=dict(type='rotate', scale=2.5))))
