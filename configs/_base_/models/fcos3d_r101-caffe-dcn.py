# FCOS3D at the paper's settings: the stock ResNet-101 caffe + DCNv2 (stages 3-4) image
# backbone with frozen stage 1 and frozen BN (meant for pretrained weights), FPN 256, the
# head with DCN on its last conv, 7-dim boxes (no velocity, no attributes), the authors'
# stage-1 code weights and box-loss SmoothL1 beta (1/7). Pretrained image backbone: set
# img_pretrained to a LOCAL copy of detectron2's resnet101_caffe (nothing is downloaded).
# Training refuses to start from random weights unless allow_random_init = True or
# load_from is set (RequirePretrainedHook).
_base_ = ['mmdet3d::_base_/models/fcos3d.py']

img_pretrained = None
allow_random_init = False
custom_hooks = [dict(type='RequirePretrainedHook', backbone_key='backbone')]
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
                   bbox_coder=dict(type='FCOS3DBBoxCoder', code_size=7),
                   # the authors' Lyft and Ithaca365 FCOS3D configs: beta 1/7 (stock 1/9)
                   loss_bbox=dict(beta=1.0 / 7.0)),
    train_cfg=dict(code_weight=[1.0, 1.0, 0.2, 1.0, 1.0, 1.0, 1.0]))
