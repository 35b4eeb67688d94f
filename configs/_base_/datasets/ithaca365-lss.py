# Ithaca365 for Lift-Splat at the authors' settings: the two front cameras; raw
# 1208 x 1920 resized by [0.42, 0.54] (test 0.48) and cropped to 384 x 896, +-5.4 deg
# rotation and flip; 3D scale [0.9, 1.1], rotation +-0.349 rad, translation std 0.5 m,
# horizontal flip; the forward range [0, 51.2] x [-25.6, 25.6] m; cam0 evaluation on
# accurately localised frames. The multi-view pipeline is the Lyft base's.
# Data: tools/create_data.py ithaca365 --root data/ithaca365-raw --out data/ithaca365
_base_ = ['./lyft-resplit-lss.py']

dataset_type = 'Ithaca365Dataset'
classes = ('car', 'pedestrian')
num_classes = len(classes)
raw_prefix = 'ithaca365-raw'
train_ann_file = 'ithaca365/ithaca365_infos_train.pkl'
test_ann_file = 'ithaca365/ithaca365_infos_test.pkl'
num_views = 2
point_cloud_range = [0.0, -25.6, -5.0, 51.2, 25.6, 3.0]
bot_pct_lim = (0.0, 0.0)                     # no bottom crop (the authors' Ithaca365 value)

load_train = [dict(_base_.load_train[0], load_dim=4),
              dict(_base_.load_train[1], num_views=num_views)] + _base_.load_train[2:]
load_test = load_train[1:2]
aug_train = [
    dict(_base_.aug_train[0], final_hw=(384, 896), resize_lim=(0.42, 0.54),
         bot_pct_lim=bot_pct_lim),
    dict(type='RandomSceneAug3D', rot_range=(-0.349, 0.349), scale_range=(0.9, 1.1),
         translation_std=(0.5, 0.5, 0.5), flip_x_ratio=0.0, flip_y_ratio=0.5),
    dict(type='ObjectRangeFilter', point_cloud_range=point_cloud_range)]
aug_test = [dict(_base_.aug_test[0], final_hw=(384, 896), resize_lim=(0.48, 0.48),
                 bot_pct_lim=bot_pct_lim)]
ithaca = dict(type=dataset_type, metainfo=dict(classes=classes),
              data_prefix=dict(pts=raw_prefix, img=raw_prefix))
train_dataloader = dict(dataset=dict(**ithaca, ann_file=train_ann_file,
                                     pipeline=load_train + aug_train + _base_.pack_train))
test_dataloader = dict(dataset=dict(**ithaca, ann_file=test_ann_file,
                                    pipeline=load_test + aug_test + _base_.pack_test))
val_dataloader = test_dataloader
test_evaluator = dict(ann_file=_base_.data_root + test_ann_file, visible_camera='cam0',
                      only_accurate_localization=True)
val_evaluator = test_evaluator
