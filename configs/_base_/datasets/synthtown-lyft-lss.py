# SynthTown in the Lyft layout for Lift-Splat: one sample per frame with its six cameras
# (load_type='frame_based'), the baseline pipelines and the AsyncDepth ones (the same
# steps plus the past traversals, rendered per camera). CPU-sized: 96 x 128 inputs.
# Data: tools/make_synthetic.py --preset demo --format lyft --out data/synthtown-lyft
#       tools/create_data.py lyft --root data/synthtown-lyft --out data/lyft-resplit
# Knobs (asyncdepth_plugin/engine/knobs.py): as the monocular configs.
# Augmentation (the authors' Lyft settings, scaled to the input size): image resize,
# bottom crop, +-5.4 deg rotation and flip recorded in img_aug_matrix (RandomImageAug3D);
# 3D rotation +-0.3925 rad, scale [0.95, 1.05], flips of both axes recorded in
# lidar_aug_matrix (RandomSceneAug3D), applied to the boxes and to the current and past
# points alike.
dataset_type = 'LyftResplitDataset'
classes = ('car', 'truck', 'bus', 'bicycle', 'pedestrian')
num_classes = len(classes)
data_root = 'data/'
raw_prefix = 'synthtown-lyft/v1.01-train'
train_ann_file = 'lyft-resplit/lyft_infos_train.pkl'
test_ann_file = 'lyft-resplit/lyft_infos_test.pkl'
num_views = 6
point_cloud_range = [-51.2, -51.2, -5.0, 51.2, 51.2, 3.0]
final_hw = (96, 128)
resize_lim = (0.80, 0.92)            # of the 128 x 153 SynthTown demo images
test_resize = 0.86
bot_pct_lim = (0.0, 0.1)
rot_lim = (-5.4, 5.4)
lidar_load_dim = 5
num_traversals = 5
test_num_traversals = None
train_past_noise = dict(sigma_t=0.0, sigma_r=0.0, seed=None)
past_noise = dict(sigma_t=0.0, sigma_r=0.0, seed=0)
sync_depth = False
scene_aug = dict(type='RandomSceneAug3D', rot_range=(-0.3925, 0.3925),
                 scale_range=(0.95, 1.05), flip_x_ratio=0.5, flip_y_ratio=0.5)

load_train = [
    dict(type='LoadPointsFromFile', coord_type='LIDAR', load_dim=lidar_load_dim, use_dim=3),
    dict(type='LoadMultiViewImageFromFiles', to_float32=True, num_views=num_views),
    dict(type='LoadAnnotations3D', with_bbox_3d=True, with_label_3d=True)]
load_test = load_train[1:2]
aug_train = [
    dict(type='RandomImageAug3D', final_hw=final_hw, resize_lim=resize_lim,
         bot_pct_lim=bot_pct_lim, rot_lim=rot_lim, rand_flip=True, is_train=True),
    scene_aug,
    dict(type='ObjectRangeFilter', point_cloud_range=point_cloud_range)]
aug_test = [
    dict(type='RandomImageAug3D', final_hw=final_hw, resize_lim=(test_resize, test_resize),
         bot_pct_lim=(0.0, 0.0), is_train=False)]
past_train = [dict(type='LoadPastTraversals', num_traversals=num_traversals,
                   select='random'),
              dict(type='PastTraversalNoise', **train_past_noise)]
past_test = [dict(type='LoadPastTraversals', num_traversals=num_traversals, select='first'),
             dict(type='PastTraversalNoise', **past_noise)]
render = [dict(type='AsyncDepthRenderer', sync=sync_depth)]
train_keys = ['img', 'points', 'gt_bboxes_3d', 'gt_labels_3d']
depth_keys = ['past_depth', 'past_mask']

train_pipeline = load_train + aug_train + [
    dict(type='PackAsyncDepthInputs', keys=train_keys)]
test_pipeline = load_test + aug_test + [dict(type='PackAsyncDepthInputs', keys=['img'])]
asyncdepth_train_pipeline = load_train + past_train + aug_train + render + [
    dict(type='PackAsyncDepthInputs', keys=train_keys + depth_keys)]
asyncdepth_test_pipeline = load_test + past_test + aug_test + render + [
    dict(type='PackAsyncDepthInputs', keys=['img'] + depth_keys)]

dataset = dict(type=dataset_type, data_root=data_root, load_type='frame_based',
               data_prefix=dict(pts=raw_prefix, img=raw_prefix),
               metainfo=dict(classes=classes))
train_dataloader = dict(
    batch_size=2, num_workers=1, persistent_workers=True,
    sampler=dict(type='ResumableSampler', shuffle=True),
    dataset=dict(**dataset, ann_file=train_ann_file, pipeline=train_pipeline,
                 test_mode=False))
test_dataloader = dict(
    batch_size=1, num_workers=1, persistent_workers=True, drop_last=False,
    sampler=dict(type='DefaultSampler', shuffle=False),
    dataset=dict(**dataset, ann_file=test_ann_file, pipeline=test_pipeline,
                 test_mode=True))
val_dataloader = test_dataloader
# frame-level predictions in the LiDAR frame: no camera merge; ann_file follows the dataset
test_evaluator = dict(type='AsyncDepthDetMetric')
val_evaluator = test_evaluator
