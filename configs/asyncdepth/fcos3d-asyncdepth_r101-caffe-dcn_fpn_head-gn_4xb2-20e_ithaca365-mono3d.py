# FCOS3D + AsyncDepth at the paper's settings on Ithaca365 (cars and pedestrians; the
# evaluation keeps boxes visible in cam0 and accurately localised frames only).
# Data: tools/create_data.py ithaca365 --root data/ithaca365-raw --out data/ithaca365
#       (offsets {0, 10, 20} m as the paper; --offsets 0 20 40 for the authors' configs)
_base_ = ['./fcos3d-asyncdepth_r101-caffe-dcn_fpn_head-gn_4xb2-20e_lyft-resplit-mono3d.py']

classes = ('car', 'pedestrian')
raw_prefix = 'ithaca365-raw'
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
