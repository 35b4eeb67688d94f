# The depth branch of the CPU configs, trained from random init (no ImageNet checkpoint,
# init_cfg=None, allowed by the CPU bases' allow_random_init): BN in train mode (frozen
# BN of a random network is an identity for ever), metres / 50 as input (raw metres, -1 to
# 90, are the authors' input to a pretrained, norm-frozen ResNet), and 32 channels: half
# the CPU image width (64), the paper's image : depth ratio (256 : 128); at 128 the depth
# channels outnumbered the image channels 2 : 1 and AsyncDepth lost near-car AP on a
# second SynthTown world (the study report).
_base_ = ['./depth-branch.py']

depth_channels = 32
depth_featurizers = dict(
    learned=dict(backbone=dict(norm_eval=False, init_cfg=None), depth_encoding='scaled', depth_scale=50.0,
                 neck=dict(out_channels=depth_channels)),
    downsample_average=dict(depth_encoding='scaled', depth_scale=50.0),
    compact=dict(neck=dict(out_channels=depth_channels)),
    compact_stride2=dict(neck=dict(out_channels=depth_channels)),
    compact_lite=dict(neck=dict(out_channels=depth_channels)),
    compact_lite_s2d=dict(neck=dict(out_channels=depth_channels)))
depth_branch = dict(depth_featurizer=depth_featurizers['learned'])
