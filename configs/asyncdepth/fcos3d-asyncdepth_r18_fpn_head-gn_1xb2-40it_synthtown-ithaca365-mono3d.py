# FCOS3D + AsyncDepth on SynthTown (Ithaca365 layout), CPU-sized: the SynthTown Lyft config
# with Ithaca365's classes (cars, pedestrians) and its evaluation (boxes visible in cam0,
# accurately localised frames only).
# Data: tools/make_synthetic.py --preset tiny --format ithaca365 --out data/synthtown-ithaca365
#       tools/create_data.py ithaca365 --root data/synthtown-ithaca365 --out data/ithaca365
_base_ = ['./fcos3d-asyncdepth_r18_fpn_head-gn_1xb2-40it_synthtown-lyft-mono3d.py']

classes = ('car', 'pedestrian')
raw_prefix = 'synthtown-ithaca365'
dataset_prefix = dict(pts=raw_prefix, img=raw_prefix)
model = dict(bbox_head=dict(num_classes=len(classes)))
train_dataloader = dict(dataset=dict(type='Ithaca365Dataset', metainfo=dict(classes=classes),
                                     data_prefix=dataset_prefix,
                                     ann_file='ithaca365/ithaca365_infos_train.pkl'))
val_dataloader = dict(dataset=dict(type='Ithaca365Dataset', metainfo=dict(classes=classes),
                                   data_prefix=dataset_prefix,
                                   ann_file='ithaca365/ithaca365_infos_test.pkl'))
test_dataloader = val_dataloader
val_evaluator = dict(ann_file='data/ithaca365/ithaca365_infos_test.pkl',
                     visible_camera='cam0', only_accurate_localization=True)
test_evaluator = val_evaluator
