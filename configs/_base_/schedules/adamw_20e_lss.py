# The authors' Lift-Splat schedule: AdamW lr 1e-4 (their README), weight decay 0.01 (none
# on Swin's position-embedding and relative-position-bias tables), the image backbone at
# 0.1 x lr, gradient clip 35, 20 epochs, 4 GPUs x 2 samples (their README's command for
# both arms; the camera-only YAML's 6 is overridden there). Their one-cycle (mmcv
# 'cyclic', target ratio 5, 40 % up): the lr rises on a cosine from the base to 5 x base
# over epochs 0-8 and falls on a cosine to 5e-5 x base at epoch 20, Adam's beta1 does
# the opposite (0.9 -> 0.9 x 0.85 / 0.95 -> 0.9), and a 500-iteration linear warm-up from
# 1e-3 x multiplies the start. Written with ratios to each group's own lr (two
# CosineAnnealingLR phases, eta_min_ratio) because mmengine's OneCycleLR takes one
# absolute peak for every group and would undo the backbone's 0.1 x (docs/experiments.md).
# fp16 is left to --amp.
_base_ = ['../default_runtime.py']

max_epochs = 20
peak_epoch = 8                                       # 40 % of the run
train_cfg = dict(type='EpochBasedTrainLoop', max_epochs=max_epochs, val_interval=5)
val_cfg = dict(type='ValLoop')
test_cfg = dict(type='TestLoop')
optim_wrapper = dict(type='OptimWrapper',
                     optimizer=dict(type='AdamW', lr=1e-4, weight_decay=0.01),
                     paramwise_cfg=dict(custom_keys={
                         'img_backbone': dict(lr_mult=0.1),
                         'absolute_pos_embed': dict(decay_mult=0.0),
                         'relative_position_bias_table': dict(decay_mult=0.0)}),
                     clip_grad=dict(max_norm=35, norm_type=2))
cycle = dict(by_epoch=True, convert_to_iter_based=True)
param_scheduler = [
    dict(type='LinearLR', start_factor=1e-3, by_epoch=False, begin=0, end=500),
    dict(type='CosineAnnealingLR', eta_min_ratio=5.0, begin=0, end=peak_epoch,
         T_max=peak_epoch, **cycle),
    dict(type='CosineAnnealingLR', eta_min_ratio=5e-5, begin=peak_epoch, end=max_epochs,
         T_max=max_epochs - peak_epoch, **cycle),
    dict(type='CosineAnnealingMomentum', eta_min_ratio=0.85 / 0.95, begin=0, end=peak_epoch,
         T_max=peak_epoch, **cycle),
    dict(type='CosineAnnealingMomentum', eta_min_ratio=1.0, begin=peak_epoch,
         end=max_epochs, T_max=max_epochs - peak_epoch, **cycle)]
default_hooks = dict(logger=dict(type='LoggerHook', interval=50),
                     checkpoint=dict(type='AtomicCheckpointHook', interval=1, max_keep_ckpts=3),
                     visualization=dict(type='Det3DVisualizationHook', draw=False))
log_processor = dict(window_size=50, by_epoch=True)
auto_scale_lr = dict(enable=False, base_batch_size=8)
