# The authors' Lift-Splat schedule: AdamW lr 1e-4 (their README), weight decay 0.01, the
# image backbone at 0.1 x lr, gradient clip 35, 500-iteration linear warm-up, 20 epochs,
# 4 GPUs x 2 samples. Their one-cycle cosine (peak 5 x base) is approximated by a cosine
# decay from the base lr (docs/experiments.md); fp16 is left to --amp.
_base_ = ['../default_runtime.py']

train_cfg = dict(type='EpochBasedTrainLoop', max_epochs=20, val_interval=5)
val_cfg = dict(type='ValLoop')
test_cfg = dict(type='TestLoop')
optim_wrapper = dict(type='OptimWrapper',
                     optimizer=dict(type='AdamW', lr=1e-4, weight_decay=0.01),
                     paramwise_cfg=dict(custom_keys={'img_backbone': dict(lr_mult=0.1)}),
                     clip_grad=dict(max_norm=35, norm_type=2))
param_scheduler = [
    dict(type='LinearLR', start_factor=0.33333333, by_epoch=False, begin=0, end=500),
    dict(type='CosineAnnealingLR', T_max=20, eta_min=1e-7, by_epoch=True, begin=0, end=20)]
default_hooks = dict(logger=dict(type='LoggerHook', interval=50),
                     checkpoint=dict(type='AtomicCheckpointHook', interval=1, max_keep_ckpts=3),
                     visualization=dict(type='Det3DVisualizationHook', draw=False))
log_processor = dict(window_size=50, by_epoch=True)
auto_scale_lr = dict(enable=False, base_batch_size=8)
