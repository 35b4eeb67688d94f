# Lyft L5, geographic re-split (y = 1000 m): monocular samples (one per camera) at full
# resolution (no resize, as the authors), random flip, 2 samples per GPU; the paper's
# metric on the held-out region.
# Data: tools/create_data.py lyft --root data/lyft --out data/lyft-resplit
dataset_type = 'LyftResplitDataset'
classes = ('car', 'truck', 'bus', 'bicycle', 'pedestrian')
num_classes = len(classes)
data_root = 'data/'
raw_prefix = 'lyft/v1.01-train'
train_ann_file = 'lyft-resplit/lyft_infos_train.pkl'
test_ann_file = 'lyft-resplit/lyft_infos_test.pkl'

# the steps, named for the AsyncDepth configs (they add the past traversals between them)
load_train = [
    dict(type='LoadImageFromFileMono3D'),
    dict(type='LoadAnnotations3D', with_bbox=True, with_label=True, with_attr_label=True,
         with_bbox_3d=True, with_label_3d=True, with_bbox_depth=True)]
load_test = load_train[:1]
aug_train = [dict(type='Resize3D', scale_factor=1.0),
             dict(type='RandomFlip3D', flip_ratio_bev_horizontal=0.5)]
aug_test = [dict(type='Resize3D', scale_factor=1.0)]
# PackAsyncDepthInputs: mmdet3d's Pack3DDetInputs that also packs past_depth / past_mask
# where a pipeline rendered them (the baselines never do)
pack_train = [dict(type='PackAsyncDepthInputs',
                   keys=['img', 'gt_bboxes', 'gt_bboxes_labels', 'attr_labels', 'gt_bboxes_3d',
                         'gt_labels_3d', 'centers_2d', 'depths'])]
pack_test = [dict(type='PackAsyncDepthInputs', keys=['img'])]
train_pipeline = load_train + aug_train + pack_train
test_pipeline = load_test + aug_test + pack_test

dataset = dict(type=dataset_type, data_root=data_root, load_type='mv_image_based',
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
# the metric scores the test dataset's frames: its info file
test_evaluator = dict(type='AsyncDepthDetMetric', ann_file=data_root + test_ann_file)
val_evaluator = test_evaluator
