# Lyft L5 (geographic re-split) for Lift-Splat at the authors' settings: one sample per
# frame with its six cameras (load_type='frame_based'); raw 1024 x 1224 resized by
# [0.60, 0.72] (test 0.66) and cropped to 384 x 800 with the bottom 17 % of the resized
# image cut in training and test alike (the authors' bot_pct_lim [0.17, 0.17]), +-5.4 deg
# rotation and flip, recorded in img_aug_matrix (RandomImageAug3D); 3D rotation
# +-0.3925 rad, scale [0.95, 1.05], flips of both axes, recorded in lidar_aug_matrix and
# applied to the boxes and to the current and past points alike (RandomSceneAug3D);
# range [-51.2, 51.2] m.
# Data: tools/create_data.py lyft --root data/lyft --out data/lyft-resplit
dataset_type = 'LyftResplitDataset'
classes = ('car', 'truck', 'bus', 'bicycle', 'pedestrian')
num_classes = len(classes)
data_root = 'data/'
raw_prefix = 'lyft/v1.01-train'
train_ann_file = 'lyft-resplit/lyft_infos_train.pkl'
test_ann_file = 'lyft-resplit/lyft_infos_test.pkl'
num_views = 6
point_cloud_range = [-51.2, -51.2, -5.0, 51.2, 51.2, 3.0]
bot_pct_lim = (0.17, 0.17)

# the steps, named for the AsyncDepth configs (they add the past traversals between them)
load_train = [
    dict(type='LoadPointsFromFile', coord_type='LIDAR', load_dim=5, use_dim=3),
    dict(type='LoadMultiViewImageFromFiles', to_float32=True, num_views=num_views),
    dict(type='LoadAnnotations3D', with_bbox_3d=True, with_label_3d=True)]
load_test = load_train[1:2]
aug_train = [
    dict(type='RandomImageAug3D', final_hw=(384, 800), resize_lim=(0.60, 0.72),
         bot_pct_lim=bot_pct_lim, rot_lim=(-5.4, 5.4), rand_flip=True, is_train=True),
    dict(type='RandomSceneAug3D', rot_range=(-0.3925, 0.3925), scale_range=(0.95, 1.05),
         flip_x_ratio=0.5, flip_y_ratio=0.5),
    dict(type='ObjectRangeFilter', point_cloud_range=point_cloud_range)]
aug_test = [dict(type='RandomImageAug3D', final_hw=(384, 800), resize_lim=(0.66, 0.66),
                 bot_pct_lim=bot_pct_lim, is_train=False)]
pack_train = [dict(type='PackAsyncDepthInputs',
                   keys=['img', 'points', 'gt_bboxes_3d', 'gt_labels_3d'])]
pack_test = [dict(type='PackAsyncDepthInputs', keys=['img'])]
train_pipeline = load_train + aug_train + pack_train
test_pipeline = load_test + aug_test + pack_test

dataset = dict(type=dataset_type, data_root=data_root, load_type='frame_based',
               data_prefix=dict(pts=raw_prefix, img=raw_prefix),
               metainfo=dict(classes=classes))
train_dataloader = dict(
    batch_size=2, num_workers=2, persistent_workers=True,
    sampler=dict(type='ResumableSampler', shuffle=True),
    dataset=dict(**dataset, ann_file=train_ann_file, pipeline=train_pipeline,
                 test_mode=False))
test_dataloader = dict(
    batch_size=1, num_workers=2, persistent_workers=True, drop_last=False,
    sampler=dict(type='DefaultSampler', shuffle=False),
    dataset=dict(**dataset, ann_file=test_ann_file, pipeline=test_pipeline,
                 test_mode=True))
val_dataloader = test_dataloader
# frame-level predictions in the LiDAR frame (no camera merge), scored against the test
# dataset's info file
test_evaluator = dict(type='AsyncDepthDetMetric', ann_file=data_root + test_ann_file)
val_evaluator = test_evaluator
