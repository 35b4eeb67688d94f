# Real Lyft L5 (geographic re-split) for Lift-Splat at the authors' settings: six cameras,
# raw 1024 x 1224 resized by [0.60, 0.72] (test 0.66) and cropped to 384 x 800 (bottom
# crop limit 0.17), +-5.4 deg rotation, flips; 3D rotation +-0.3925 rad, scale
# [0.95, 1.05], flips of both axes; range [-51.2, 51.2] m.
# Data: tools/create_data.py lyft --root data/lyft --out data/lyft-resplit
_base_ = ['./synthtown-lyft-lss.py']

raw_prefix = 'lyft/v1.01-train'
num_views = 6
point_cloud_range = [-51.2, -51.2, -5.0, 51.2, 51.2, 3.0]
final_hw = (384, 800)
scene_aug = dict(type='RandomSceneAug3D', rot_range=(-0.3925, 0.3925),
                 scale_range=(0.95, 1.05), flip_x_ratio=0.5, flip_y_ratio=0.5)
# the base's steps with this dataset's sizes (variables of a base cannot enter
# expressions here, so the pipelines are spelt out)
load_train = [
    dict(type='LoadPointsFromFile', coord_type='LIDAR', load_dim=5, use_dim=3),
    dict(type='LoadMultiViewImageFromFiles', to_float32=True, num_views=num_views),
    dict(type='LoadAnnotations3D', with_bbox_3d=True, with_label_3d=True)]
load_test = load_train[1:2]
aug_train = [
    dict(type='RandomImageAug3D', final_hw=final_hw, resize_lim=(0.60, 0.72), bot_pct_lim=(0.0, 0.17),
         rot_lim=(-5.4, 5.4), rand_flip=True, is_train=True),
    scene_aug,
    dict(type='ObjectRangeFilter', point_cloud_range=point_cloud_range)]
aug_test = [dict(type='RandomImageAug3D', final_hw=final_hw, resize_lim=(0.66, 0.66),
                 bot_pct_lim=(0.0, 0.0), is_train=False)]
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
data = dict(data_prefix=dict(pts=raw_prefix, img=raw_prefix))       # knob raw_prefix
train_dataloader = dict(batch_size=2, num_workers=2,
                        dataset=dict(**data, pipeline=train_pipeline))
test_dataloader = dict(num_workers=2, dataset=dict(**data, pipeline=test_pipeline))
val_dataloader = test_dataloader
