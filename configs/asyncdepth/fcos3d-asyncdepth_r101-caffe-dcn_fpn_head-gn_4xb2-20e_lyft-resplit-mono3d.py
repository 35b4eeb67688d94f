# FCOS3D + AsyncDepth at the paper's settings on Lyft L5 (geographic re-split), stage 1:
# the stock ResNet-101 caffe + DCNv2 (stages 3-4) image backbone, FPN 256, the AsyncDepth
# branch (ResNet-18 + FPN 128, mean over 5 traversals), head in_channels 384, 7-dim boxes,
# code weights [1, 1, 0.2, 1, 1, 1, 1], SGD lr 0.002, 500-iteration warm-up, steps at
# epochs 10 and 15, 20 epochs; full-resolution images (no resize), random flip.
# Stage 2 of the authors: load_from this run, code_weight all 1, lr 0.001, 20 epochs.
# Pretrained image backbone: set img_pretrained to a LOCAL copy of detectron2's
# resnet101_caffe (no download here); None trains from scratch.
# Data: tools/create_data.py lyft --root data/lyft --out data/lyft-resplit
_base_ = ['./fcos3d-asyncdepth_r18_fpn_head-gn_1xb2-40it_synthtown-lyft-mono3d.py']

img_pretrained = None
raw_prefix = 'lyft/v1.01-train'
model = dict(
    backbone=dict(
        _delete_=True, type='mmdet.ResNet', depth=101, num_stages=4, out_indices=(0, 1, 2, 3),
        frozen_stages=1, norm_cfg=dict(type='BN', requires_grad=False), norm_eval=True,
        style='caffe', dcn=dict(type='DCNv2', deform_groups=1, fallback_on_stride=False),
        stage_with_dcn=(False, False, True, True),
        init_cfg=None if img_pretrained is None else dict(type='Pretrained',
                                                          checkpoint=img_pretrained)),
    neck=dict(in_channels=[256, 512, 1024, 2048]))

dataset_prefix = dict(pts=raw_prefix, img=raw_prefix)
train_dataloader = dict(batch_size=2, dataset=dict(data_prefix=dataset_prefix))
val_dataloader = dict(dataset=dict(data_prefix=dataset_prefix))
test_dataloader = val_dataloader

train_cfg = dict(_delete_=True, type='EpochBasedTrainLoop', max_epochs=20, val_interval=5)
optim_wrapper = dict(optimizer=dict(lr=0.002))
param_scheduler = [
    dict(type='LinearLR', start_factor=1.0 / 3, by_epoch=False, begin=0, end=500),
    dict(type='MultiStepLR', begin=0, end=20, by_epoch=True, milestones=[10, 15],
         gamma=0.1)]
default_hooks = dict(logger=dict(interval=50),
                     checkpoint=dict(_delete_=True, type='CheckpointHook', interval=1,
                                     max_keep_ckpts=3))
log_processor = dict(window_size=50, by_epoch=True)
auto_scale_lr = dict(enable=False, base_batch_size=8)
