# Ithaca365: the monocular samples and pipelines of the Lyft base, Ithaca365's dataset
# class and classes (car, pedestrian); the evaluation keeps boxes visible in cam0 and
# accurately localised frames only (the paper's protocol).
# Data: tools/create_data.py ithaca365 --root data/ithaca365-raw --out data/ithaca365
#       (offsets {0, 10, 20} m as the paper; --offsets 0 20 40 for the authors' configs)
_base_ = ['./lyft-resplit-mono3d.py']

dataset_type = 'Ithaca365Dataset'
classes = ('car', 'pedestrian')
num_classes = len(classes)
raw_prefix = 'ithaca365-raw'
train_ann_file = 'ithaca365/ithaca365_infos_train.pkl'
test_ann_file = 'ithaca365/ithaca365_infos_test.pkl'
ithaca = dict(type=dataset_type, metainfo=dict(classes=classes),
              data_prefix=dict(pts=raw_prefix, img=raw_prefix))
train_dataloader = dict(dataset=dict(**ithaca, ann_file=train_ann_file))
test_dataloader = dict(dataset=dict(**ithaca, ann_file=test_ann_file))
val_dataloader = test_dataloader
test_evaluator = dict(ann_file=_base_.data_root + test_ann_file, visible_camera='cam0',
                      only_accurate_localization=True)
val_evaluator = test_evaluator
