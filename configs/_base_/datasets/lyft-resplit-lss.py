# Lyft L5 (geographic re-split) for Lift-Splat at the authors' settings: the Lyft base with
# one sample per frame and its six cameras (load_type='frame_based'); raw 1024 x 1224
# resized by [0.60, 0.72] (test 0.66) and cropped to 384 x 800 with the bottom 17 % of
# the resized image cut in training and test alike (the authors' bot_pct_lim
# [0.17, 0.17]), +-5.4 deg rotation (of the raw image about its centre, before the resize,
# as the authors' rotate_first) and flip, recorded in img_aug_matrix (RandomImageAug3D);
# 3D rotation +-0.3925 rad, scale [0.95, 1.05], flips of both axes, recorded in
# lidar_aug_matrix and applied to the boxes and to the current and past points alike
# (RandomSceneAug3D);
# range [-51.2, 51.2] m. Frame-level predictions in the LiDAR frame: no camera merge.
# Data: tools/create_data.py lyft --root data/lyft --out data/lyft-resplit
_base_ = ['./lyft-resplit-mono3d.py']

num_views = 6
point_cloud_range = [-51.2, -51.2, -5.0, 51.2, 51.2, 3.0]
bot_pct_lim = (0.17, 0.17)
load_train = [
    dict(type='LoadPointsFromFile', coord_type='LIDAR', load_dim=5, use_dim=3),
    dict(type='LoadMultiViewImageFromFiles', to_float32=True, num_views=num_views),
    dict(type='LoadAnnotations3D', with_bbox_3d=True, with_label_3d=True)]
load_test = load_train[1:2]
aug_train = [
    dict(type='RandomImageAug3D', final_hw=(384, 800), resize_lim=(0.60, 0.72),
         bot_pct_lim=bot_pct_lim, rot_lim=(-5.4, 5.4), rand_flip=True, is_train=True,
         rotate_first=True),
    dict(type='RandomSceneAug3D', rot_range=(-0.3925, 0.3925), scale_range=(0.95, 1.05),
         flip_x_ratio=0.5, flip_y_ratio=0.5),
    dict(type='ObjectRangeFilter', point_cloud_range=point_cloud_range)]
aug_test = [dict(type='RandomImageAug3D', final_hw=(384, 800), resize_lim=(0.66, 0.66),
                 bot_pct_lim=bot_pct_lim, is_train=False)]
pack_train = [dict(type='PackAsyncDepthInputs',
                   keys=['img', 'points', 'gt_bboxes_3d', 'gt_labels_3d'])]
train_pipeline = load_train + aug_train + pack_train
test_pipeline = load_test + aug_test + _base_.pack_test
train_dataloader = dict(dataset=dict(load_type='frame_based', pipeline=train_pipeline))
test_dataloader = val_dataloader = dict(dataset=dict(load_type='frame_based',
                                                     pipeline=test_pipeline))
