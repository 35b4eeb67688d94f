# The study's Lift-Splat baseline (Ithaca365 layout): the library's CPU Lift-Splat with
# its head on the authors' 0.8 m cells, 2000 iterations.
_base_ = ['../../../../configs/lss/lss_r18-scratch_resnet-bev_centerhead_1xb2-3000it_synthtown-ithaca365.py']
max_iters = 2000
train_cfg = dict(max_iters=max_iters, val_interval=max_iters)
param_scheduler = [_base_.param_scheduler[0],
                   dict(_base_.param_scheduler[1], end=max_iters, T_max=max_iters)]
# measured before the library's Lift-Splat took the authors' pixel conventions (frustum
# columns on linspace(0, W - 1), depth targets inside the raw image) and their NMS per
# class: pixel centres, every projected point supervised, rotated NMS for every class
model = dict(view_transform=dict(pixel_positions='centres', depth_target_raw_bounds=False),
             test_cfg=dict(class_nms=None))
