# Iteration-based AdamW for training from random init on a CPU: linear warm-up, then
# cosine decay to the end; checkpoints every 500 iterations (a killed run resumes with
# --resume, by position: with the datasets' ResumableSampler nothing already trained on is
# loaded again, engine/train_loop.py). The shorthand max_iters sets the length, and the cosine
# follows it.
# On the plugin's default runtime (mmdet3d's, with the plugin imported).
_base_ = ['../default_runtime.py']

max_iters = 3000
train_cfg = dict(type='ResumableIterBasedTrainLoop', max_iters=max_iters,
                 val_interval=max_iters)
val_cfg = dict(type='ValLoop')
test_cfg = dict(type='TestLoop')
optim_wrapper = dict(type='OptimWrapper',
                     optimizer=dict(type='AdamW', lr=1e-3, weight_decay=1e-4),
                     paramwise_cfg=dict(bias_decay_mult=0.0, norm_decay_mult=0.0),
                     clip_grad=dict(max_norm=35, norm_type=2))
param_scheduler = [
    dict(type='LinearLR', start_factor=0.1, by_epoch=False, begin=0, end=100),
    dict(type='CosineAnnealingLR', by_epoch=False, begin=0, end=max_iters, T_max=max_iters,
         eta_min=1e-5)]
default_hooks = dict(
    logger=dict(type='LoggerHook', interval=50),
    checkpoint=dict(type='AtomicCheckpointHook', by_epoch=False, interval=500, max_keep_ckpts=2),
    visualization=dict(type='Det3DVisualizationHook', draw=False))
log_processor = dict(window_size=50, by_epoch=False)
randomness = dict(seed=0)
