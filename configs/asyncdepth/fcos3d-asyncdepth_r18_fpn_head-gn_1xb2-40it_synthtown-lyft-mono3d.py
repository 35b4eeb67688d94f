# FCOS3D + AsyncDepth on SynthTown (Lyft layout), CPU-sized: the stock mmdet3d FCOS3D with
# a ResNet-18 image backbone, the AsyncDepth depth branch (ResNet-18 + FPN on past-traversal
# depth maps, masked mean over 5 traversals) concatenated per level (head in_channels
# 256 + 128, the authors' way), 7-dim boxes (Lyft has no velocity or attributes).
# Data: tools/make_synthetic.py --preset tiny --out data/synthtown-lyft, then
#       tools/create_data.py lyft --root data/synthtown-lyft --out data/lyft-resplit
_base_ = ['mmdet3d::fcos3d/fcos3d_r101-caffe-dcn_fpn_head-gn_8xb2-1x_nus-mono3d.py']
custom_imports = dict(imports=['asyncdepth_plugin'], allow_failed_imports=False)

classes = ('car', 'truck', 'bus', 'bicycle', 'pedestrian')
data_root = 'data/'
raw_prefix = 'synthtown-lyft/v1.01-train'
num_traversals = 5

model = dict(
    type='AsyncDepthFCOSMono3D',
    data_preprocessor=dict(type='AsyncDepthDataPreprocessor'),
    backbone=dict(depth=18, style='pytorch', dcn=None, stage_with_dcn=(False, ) * 4,
                  init_cfg=None),
    neck=dict(in_channels=[64, 128, 256, 512]),
    depth_featurizer=dict(type='DepthFeaturizer', pool='mean'),
    fusion=dict(type='FusionConcat'),
    bbox_head=dict(num_classes=len(classes), in_channels=256 + 128, bbox_code_size=7,
                   pred_attrs=False,
                   pred_velo=False, group_reg_dims=(2, 1, 3, 1),
                   reg_branch=((256, ), (256, ), (256, ), (256, )),
                   bbox_coder=dict(type='FCOS3DBBoxCoder', code_size=7)),
    train_cfg=dict(code_weight=[1.0, 1.0, 0.2, 1.0, 1.0, 1.0, 1.0]))

train_pipeline = [
    dict(type='LoadImageFromFileMono3D'),
    dict(type='LoadAnnotations3D', with_bbox=True, with_label=True, with_attr_label=True,
         with_bbox_3d=True, with_label_3d=True, with_bbox_depth=True),
    dict(type='LoadPastTraversals', num_traversals=num_traversals, select='random'),
    dict(type='Resize3D', scale_factor=1.0),
    dict(type='RandomFlip3D', flip_ratio_bev_horizontal=0.5),
    dict(type='AsyncDepthRenderer'),
    dict(type='PackAsyncDepthInputs',
         keys=['img', 'gt_bboxes', 'gt_bboxes_labels', 'attr_labels', 'gt_bboxes_3d',
               'gt_labels_3d', 'centers_2d', 'depths', 'past_depth', 'past_mask']),
]
test_pipeline = [
    dict(type='LoadImageFromFileMono3D'),
    dict(type='LoadPastTraversals', num_traversals=num_traversals, select='first'),
    dict(type='Resize3D', scale_factor=1.0),
    dict(type='AsyncDepthRenderer'),
    dict(type='PackAsyncDepthInputs', keys=['img', 'past_depth', 'past_mask']),
]

dataset = dict(type='LyftResplitDataset', data_root=data_root, load_type='mv_image_based',
               data_prefix=dict(pts=raw_prefix, img=raw_prefix), metainfo=dict(classes=classes))
train_dataloader = dict(
    _delete_=True, batch_size=2, num_workers=0, persistent_workers=False,
    sampler=dict(type='DefaultSampler', shuffle=True),
    dataset=dict(**dataset, ann_file='lyft-resplit/lyft_infos_train.pkl',
                 pipeline=train_pipeline, test_mode=False))
test_dataloader = dict(
    _delete_=True, batch_size=1, num_workers=0, persistent_workers=False, drop_last=False,
    sampler=dict(type='DefaultSampler', shuffle=False),
    dataset=dict(**dataset, ann_file='lyft-resplit/lyft_infos_test.pkl',
                 pipeline=test_pipeline, test_mode=True))
val_dataloader = test_dataloader
test_evaluator = dict(_delete_=True, type='AsyncDepthDetMetric',
                      ann_file=data_root + 'lyft-resplit/lyft_infos_test.pkl')
val_evaluator = test_evaluator

train_cfg = dict(_delete_=True, type='IterBasedTrainLoop', max_iters=40, val_interval=40)
val_cfg = dict(type='ValLoop')
test_cfg = dict(type='TestLoop')
param_scheduler = [dict(type='LinearLR', start_factor=1.0 / 3, by_epoch=False, begin=0,
                        end=10)]
default_hooks = dict(
    logger=dict(type='LoggerHook', interval=5),
    checkpoint=dict(type='CheckpointHook', by_epoch=False, interval=20, max_keep_ckpts=2),
    visualization=dict(type='Det3DVisualizationHook', draw=False))
log_processor = dict(window_size=5, by_epoch=False)
