# The AsyncDepth depth branch at the authors' settings, for the AsyncDepth configs
# (model = dict(_base_.depth_branch, type='AsyncDepth...')): ResNet-18 (1 input channel,
# norm_eval as the authors) + FPN 128 on each traversal's raw-metre depth map, mean over
# traversals, concatenated per level. depth_featurizers holds every variant of the
# ablations; the shorthand depth_featurizer_type picks one, depth_pool, depth_channels and
# depth_featurizer_init set it up (docs/experiments.md).
# The ResNet-18 starts from the authors' ImageNet weights, mmcv's resnet18_v1c
# (open-mmlab://resnet18_v1c, resnet18_v1c-b5776b93.pth), read from a LOCAL file: nothing is
# downloaded. Its deep stem does not match the 1-channel conv1 / bn1, which stay random
# while layers 1-4 load (non-strict, as the authors' loader). Another copy:
# --cfg-options depth_featurizer_init=PATH (the shorthand). RequirePretrainedHook stops a
# training run whose file is missing, unless allow_random_init = True.
depth_checkpoint = 'checkpoints/resnet18_v1c.pth'
depth_backbone = dict(type='mmdet.ResNet', depth=18, in_channels=1, num_stages=4,
                      out_indices=(0, 1, 2, 3), style='pytorch', norm_eval=True,
                      norm_cfg=dict(type='BN', requires_grad=True),
                      init_cfg=dict(type='Pretrained', checkpoint=depth_checkpoint))
depth_fpn = dict(type='mmdet.FPN', in_channels=[64, 128, 256, 512], out_channels=128,
                 start_level=1, add_extra_convs='on_output', num_outs=5,
                 relu_before_extra_convs=True)
# the CNN of the compact featurizers: a half-width ResNet-18 on the 4 statistics channels
# (CompactDepthFeaturizer's default), and its FPN
compact_backbone = dict(type='mmdet.ResNet', depth=18, in_channels=4, base_channels=32,
                        num_stages=4, out_indices=(0, 1, 2, 3), style='pytorch',
                        norm_eval=False, norm_cfg=dict(type='BN', requires_grad=True),
                        init_cfg=None)
compact_fpn = dict(type='mmdet.FPN', in_channels=[32, 64, 128, 256], out_channels=128,
                   add_extra_convs='on_output', num_outs=5, relu_before_extra_convs=True)
depth_featurizers = dict(
    learned=dict(type='DepthFeaturizer', backbone=depth_backbone, neck=depth_fpn,
                 pool='mean', depth_encoding='raw'),
    downsample_average=dict(type='DownsampleAverage', strides=(8, 16, 32, 64, 128),
                            depth_encoding='raw'),
    # beyond the paper: per-pixel traversal statistics through ONE half-width ResNet-18
    compact=dict(type='CompactDepthFeaturizer', depth_encoding='scaled', depth_scale=50.0,
                 neck=dict(compact_fpn, start_level=1)),
    # the same on depth maps max-pooled x2 (a quarter of the work); the FPN starts at
    # level 0 so the levels keep the image strides 8..128
    compact_stride2=dict(type='CompactDepthFeaturizer', input_stride=2,
                         depth_encoding='scaled', depth_scale=50.0,
                         neck=dict(compact_fpn, start_level=0)),
    # the cheapest: maps pooled x2 and a quarter-width ResNet-18 (base 16); +7-12 % CPU
    # latency, but 36 % of compact's gain on SynthTown (SynthTown study report,
    # "Depth branches: accuracy against latency")
    compact_lite=dict(type='CompactDepthFeaturizer', input_stride=2,
                      depth_encoding='scaled', depth_scale=50.0,
                      backbone=dict(compact_backbone, base_channels=16),
                      neck=dict(compact_fpn, in_channels=[16, 32, 64, 128], start_level=0)),
    # compact_lite's CNN on the FULL-resolution statistics, each 2 x 2 cell's pixels
    # stacked as 16 channels (space to depth) instead of the maps max-pooled x2
    compact_lite_s2d=dict(type='CompactDepthFeaturizer', input_stride=2,
                          input_reduce='space_to_depth', depth_encoding='scaled',
                          depth_scale=50.0,
                          backbone=dict(compact_backbone, base_channels=16, in_channels=16),
                          neck=dict(compact_fpn, in_channels=[16, 32, 64, 128],
                                    start_level=0)),
)
depth_branch = dict(depth_featurizer=depth_featurizers['learned'],
                    fusion=dict(type='FusionConcat'))
# Lift-Splat: the stride-8 level joins the image features before the depth net
lss_fusion = dict(type='FusionConcat', depth_levels=[0])
