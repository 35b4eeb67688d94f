# FCOS3D at the paper's settings: the stock ResNet-101 caffe + DCNv2 (stages 3-4) image
# backbone with frozen stage 1 and frozen BN (meant for pretrained weights), FPN 256, the
# head with DCN on its last conv, 7-dim boxes (no velocity, no attributes), the authors'
# stage-1 code weights. Pretrained image backbone: set img_pretrained to a LOCAL copy of
# detectron2's resnet101_caffe (nothing is downloaded); None trains from scratch.
# The AsyncDepth branch at the authors' settings (raw metres, norm_eval, mean of 5).
_base_ = ['mmdet3d::_base_/models/fcos3d.py']

img_pretrained = None
model = dict(
    data_preprocessor=dict(type='AsyncDepthDataPreprocessor', mean=[103.530, 116.280, 123.675],
                           std=[1.0, 1.0, 1.0], bgr_to_rgb=False, pad_size_divisor=32),
    backbone=dict(
        dcn=dict(type='DCNv2', deform_groups=1, fallback_on_stride=False),
        stage_with_dcn=(False, False, True, True),
        init_cfg=None if img_pretrained is None else dict(type='Pretrained',
                                                          checkpoint=img_pretrained)),
    bbox_head=dict(bbox_code_size=7, pred_attrs=False, pred_velo=False,
                   group_reg_dims=(2, 1, 3, 1), reg_branch=((256, ), ) * 4,
                   bbox_coder=dict(type='FCOS3DBBoxCoder', code_size=7)),
    train_cfg=dict(code_weight=[1.0, 1.0, 0.2, 1.0, 1.0, 1.0, 1.0]))

# The authors' depth branch; with their resnet18_v1c checkpoint (a LOCAL file) set
# depth_featurizer_init = PATH: the deep-stem conv1/bn1 stay random, layers 1-4 load.
depth_backbone = dict(type='mmdet.ResNet', depth=18, in_channels=1, num_stages=4,
                      out_indices=(0, 1, 2, 3), style='pytorch', norm_eval=True,
                      norm_cfg=dict(type='BN', requires_grad=True), init_cfg=None)
depth_fpn = dict(type='mmdet.FPN', in_channels=[64, 128, 256, 512], out_channels=128,
                 start_level=1, add_extra_convs='on_output', num_outs=5,
                 relu_before_extra_convs=True)
depth_featurizers = dict(
    learned=dict(type='DepthFeaturizer', backbone=depth_backbone, neck=depth_fpn,
                 pool='mean'),
    downsample_average=dict(type='DownsampleAverage', strides=(8, 16, 32, 64, 128)),
)
depth_featurizer_type = 'learned'
depth_pool = 'mean'
depth_featurizer_init = None
asyncdepth_model = dict(type='AsyncDepthFCOSMono3D',
                        depth_featurizer=depth_featurizers['learned'],
                        fusion=dict(type='FusionConcat'))
