# SynthTown in the Ithaca365 layout for Lift-Splat: the two front cameras of a frame, the
# forward range of the authors' Ithaca365 setting, their 3D augmentation (scale
# [0.9, 1.1], rotation +-0.349 rad, translation std 0.5 m, horizontal flip), cam0
# evaluation on accurately localised frames.
# Data: tools/make_synthetic.py --preset demo --format ithaca365 --out data/synthtown-ithaca365
#       tools/create_data.py ithaca365 --root data/synthtown-ithaca365 --out data/ithaca365
_base_ = ['./synthtown-lyft-lss.py']

dataset_type = 'Ithaca365Dataset'
classes = ('car', 'pedestrian')
num_classes = len(classes)
raw_prefix = 'synthtown-ithaca365'
train_ann_file = 'ithaca365/ithaca365_infos_train.pkl'
test_ann_file = 'ithaca365/ithaca365_infos_test.pkl'
num_views = 2
point_cloud_range = [0.0, -25.6, -5.0, 51.2, 25.6, 3.0]
final_hw = (96, 160)
resize_lim = (0.80, 0.92)            # of the 120 x 192 SynthTown demo images
test_resize = 0.86
lidar_load_dim = 4
scene_aug = dict(type='RandomSceneAug3D', rot_range=(-0.349, 0.349),
                 scale_range=(0.9, 1.1), translation_std=(0.5, 0.5, 0.5),
                 flip_x_ratio=0.0, flip_y_ratio=0.5)

load_train = [
    dict(type='LoadPointsFromFile', coord_type='LIDAR', load_dim=lidar_load_dim, use_dim=3),
    dict(type='LoadMultiViewImageFromFiles', to_float32=True, num_views=num_views),
    dict(type='LoadAnnotations3D', with_bbox_3d=True, with_label_3d=True)]
load_test = load_train[1:2]
aug_train = [
    dict(type='RandomImageAug3D', final_hw=final_hw, resize_lim=resize_lim,
         bot_pct_lim=(0.0, 0.1), rot_lim=(-5.4, 5.4), rand_flip=True, is_train=True),
    scene_aug,
    dict(type='ObjectRangeFilter', point_cloud_range=point_cloud_range)]
aug_test = [
    dict(type='RandomImageAug3D', final_hw=final_hw, resize_lim=(test_resize, test_resize),
         bot_pct_lim=(0.0, 0.0), is_train=False)]
# the Lyft base's steps with this layout's loaders and sizes (variables of a base
# cannot enter expressions here, so the lists are spelt out)
past_train = [dict(type='LoadPastTraversals', num_traversals=5, select='random'),
              dict(type='PastTraversalNoise', sigma_t=0.0, sigma_r=0.0, seed=None)]
past_test = [dict(type='LoadPastTraversals', num_traversals=5, select='first'),
             dict(type='PastTraversalNoise', sigma_t=0.0, sigma_r=0.0, seed=0)]
render = [dict(type='AsyncDepthRenderer', sync=False)]
train_keys = ['img', 'points', 'gt_bboxes_3d', 'gt_labels_3d']
depth_keys = ['past_depth', 'past_mask']
train_pipeline = load_train + aug_train + [
    dict(type='PackAsyncDepthInputs', keys=train_keys)]
test_pipeline = load_test + aug_test + [dict(type='PackAsyncDepthInputs', keys=['img'])]
asyncdepth_train_pipeline = load_train + past_train + aug_train + render + [
    dict(type='PackAsyncDepthInputs', keys=train_keys + depth_keys)]
asyncdepth_test_pipeline = load_test + past_test + aug_test + render + [
    dict(type='PackAsyncDepthInputs', keys=['img'] + depth_keys)]

ithaca = dict(type=dataset_type, metainfo=dict(classes=classes),
              data_prefix=dict(pts=raw_prefix, img=raw_prefix))      # knob raw_prefix
train_dataloader = dict(dataset=dict(**ithaca, ann_file=train_ann_file,
                                     pipeline=train_pipeline))
test_dataloader = dict(dataset=dict(**ithaca, ann_file=test_ann_file,
                                    pipeline=test_pipeline))
val_dataloader = test_dataloader
test_evaluator = dict(visible_camera='cam0', only_accurate_localization=True)
val_evaluator = test_evaluator
