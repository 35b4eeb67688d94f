# Ithaca365 for Lift-Splat at the authors' settings: the Ithaca365 base (classes, cam0
# evaluation on accurately localised frames) with one sample per frame and its two front
# cameras; raw 1208 x 1920 resized by [0.42, 0.54] (test 0.48) and cropped to 384 x 896,
# +-5.4 deg rotation (of the raw image, as the authors' rotate_first) and flip; 3D scale
# [0.9, 1.1], rotation +-0.349 rad, translation std 0.5 m, horizontal flip; the forward
# range [0, 51.2] x [-25.6, 25.6] m.
# Data: tools/create_data.py ithaca365 --root data/ithaca365-raw --out data/ithaca365
_base_ = ['./ithaca365-mono3d.py']

num_views = 2
point_cloud_range = [0.0, -25.6, -5.0, 51.2, 25.6, 3.0]
load_train = [dict(type='LoadPointsFromFile', coord_type='LIDAR', load_dim=4, use_dim=3),
              dict(type='LoadMultiViewImageFromFiles', to_float32=True, num_views=num_views),
              dict(type='LoadAnnotations3D', with_bbox_3d=True, with_label_3d=True)]
load_test = load_train[1:2]
aug_train = [dict(type='RandomImageAug3D', final_hw=(384, 896), resize_lim=(0.42, 0.54),
                  bot_pct_lim=(0.0, 0.0), rot_lim=(-5.4, 5.4), rand_flip=True, is_train=True,
                  rotate_first=True),
             dict(type='RandomSceneAug3D', rot_range=(-0.349, 0.349), scale_range=(0.9, 1.1),
                  translation_std=(0.5, 0.5, 0.5), flip_x_ratio=0.0, flip_y_ratio=0.5),
             dict(type='ObjectRangeFilter', point_cloud_range=point_cloud_range)]
pack_train = [dict(type='PackAsyncDepthInputs',
                   keys=['img', 'points', 'gt_bboxes_3d', 'gt_labels_3d'])]
aug_test = [dict(type='RandomImageAug3D', final_hw=(384, 896), resize_lim=(0.48, 0.48),
                 bot_pct_lim=(0.0, 0.0), is_train=False)]
train_pipeline = load_train + aug_train + pack_train
test_pipeline = load_test + aug_test + _base_.pack_test
frames = dict(load_type='frame_based')
train_dataloader = dict(dataset=dict(frames, pipeline=train_pipeline))
test_dataloader = val_dataloader = dict(dataset=dict(frames, pipeline=test_pipeline))
