# The authors' FCOS3D stage 1: SGD lr 0.002 (4 GPUs x 4 images), 500-iteration warm-up,
# steps at epochs 10 and 15, 20 epochs. Stage 2: load_from the stage-1 run, code_weight all
# 1, lr 0.001, 20 epochs: configs/fcos3d/*_finetune.py, configs/asyncdepth/*_finetune.py.
# On the plugin's default runtime (mmdet3d's, with the plugin imported).
_base_ = ['../default_runtime.py']

train_cfg = dict(type='EpochBasedTrainLoop', max_epochs=20, val_interval=5)
val_cfg = dict(type='ValLoop')
test_cfg = dict(type='TestLoop')
optim_wrapper = dict(type='OptimWrapper',
                     optimizer=dict(type='SGD', lr=0.002, momentum=0.9, weight_decay=0.0001),
                     paramwise_cfg=dict(bias_lr_mult=2., bias_decay_mult=0.),
                     clip_grad=dict(max_norm=35, norm_type=2))
param_scheduler = [
    dict(type='LinearLR', start_factor=1.0 / 3, by_epoch=False, begin=0, end=500),
    dict(type='MultiStepLR', begin=0, end=20, by_epoch=True, milestones=[10, 15],
         gamma=0.1)]
default_hooks = dict(logger=dict(type='LoggerHook', interval=50),
                     checkpoint=dict(type='AtomicCheckpointHook', interval=1, max_keep_ckpts=3),
                     visualization=dict(type='Det3DVisualizationHook', draw=False))
log_processor = dict(window_size=50, by_epoch=True)
auto_scale_lr = dict(enable=False, base_batch_size=16)
