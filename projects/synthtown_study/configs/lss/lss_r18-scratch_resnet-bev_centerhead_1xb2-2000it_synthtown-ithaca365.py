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
# and the image rotated after the resize and crop (not the raw image about its centre)
aug_train = [dict(_base_.aug_train[0], rotate_first=False)] + _base_.aug_train[1:]
train_dataloader = dict(dataset=dict(pipeline=_base_.load_train + aug_train + _base_.pack_train))
