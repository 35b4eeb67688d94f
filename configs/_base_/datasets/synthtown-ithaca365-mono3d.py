# SynthTown in the Ithaca365 layout: the Lyft-layout settings with Ithaca365's classes,
# dataset class and evaluation (boxes visible in cam0, accurately localised frames only).
# Data: tools/make_synthetic.py --preset demo --format ithaca365 --out data/synthtown-ithaca365
#       tools/create_data.py ithaca365 --root data/synthtown-ithaca365 --out data/ithaca365
_base_ = ['./synthtown-lyft-mono3d.py']

dataset_type = 'Ithaca365Dataset'
classes = ('car', 'pedestrian')
num_classes = len(classes)
raw_prefix = 'synthtown-ithaca365'
train_ann_file = 'ithaca365/ithaca365_infos_train.pkl'
test_ann_file = 'ithaca365/ithaca365_infos_test.pkl'
ithaca = dict(type=dataset_type, metainfo=dict(classes=classes),
              data_prefix=dict(pts=raw_prefix, img=raw_prefix))      # knob raw_prefix
train_dataloader = dict(dataset=dict(**ithaca, ann_file=train_ann_file))
test_dataloader = dict(dataset=dict(**ithaca, ann_file=test_ann_file))
val_dataloader = test_dataloader
test_evaluator = dict(visible_camera='cam0', only_accurate_localization=True)
val_evaluator = test_evaluator
