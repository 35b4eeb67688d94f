# SynthTown in the Lyft layout, monocular samples (one per camera), with the baseline
# pipelines and the AsyncDepth ones (the same steps plus the past traversals).
# Data: tools/make_synthetic.py --preset demo --format lyft --out data/synthtown-lyft
#       tools/create_data.py lyft --root data/synthtown-lyft --out data/lyft-resplit
# Knobs (asyncdepth_plugin/engine/knobs.py; --cfg-options KEY=VALUE): data_root,
# raw_prefix, train_ann_file, test_ann_file, classes, num_traversals, test_num_traversals,
# past_noise, train_past_noise, sync_depth.
dataset_type = 'LyftResplitDataset'
classes = ('car', 'truck', 'bus', 'bicycle', 'pedestrian')
num_classes = len(classes)
data_root = 'data/'
raw_prefix = 'synthtown-lyft/v1.01-train'
train_ann_file = 'lyft-resplit/lyft_infos_train.pkl'
test_ann_file = 'lyft-resplit/lyft_infos_test.pkl'
num_traversals = 5
test_num_traversals = None
train_past_noise = dict(sigma_t=0.0, sigma_r=0.0, seed=None)
past_noise = dict(sigma_t=0.0, sigma_r=0.0, seed=0)
sync_depth = False

load_train = [
    dict(type='LoadImageFromFileMono3D'),
    dict(type='LoadAnnotations3D', with_bbox=True, with_label=True, with_attr_label=True,
         with_bbox_3d=True, with_label_3d=True, with_bbox_depth=True)]
aug_train = [dict(type='Resize3D', scale_factor=1.0),
             dict(type='RandomFlip3D', flip_ratio_bev_horizontal=0.5)]
aug_test = [dict(type='Resize3D', scale_factor=1.0)]
# Before the image augmentation (it records the original intrinsics), rendered after it.
past_train = [dict(type='LoadPastTraversals', num_traversals=num_traversals,
                   select='random'),
              dict(type='PastTraversalNoise', **train_past_noise)]
past_test = [dict(type='LoadPastTraversals', num_traversals=num_traversals, select='first'),
             dict(type='PastTraversalNoise', **past_noise)]
render = [dict(type='AsyncDepthRenderer', sync=sync_depth)]
train_keys = ['img', 'gt_bboxes', 'gt_bboxes_labels', 'attr_labels', 'gt_bboxes_3d',
              'gt_labels_3d', 'centers_2d', 'depths']
depth_keys = ['past_depth', 'past_mask']

train_pipeline = load_train + aug_train + [
    dict(type='PackAsyncDepthInputs', keys=train_keys)]
test_pipeline = load_train[:1] + aug_test + [
    dict(type='PackAsyncDepthInputs', keys=['img'])]
asyncdepth_train_pipeline = load_train + past_train + aug_train + render + [
    dict(type='PackAsyncDepthInputs', keys=train_keys + depth_keys)]
asyncdepth_test_pipeline = load_train[:1] + past_test + aug_test + render + [
    dict(type='PackAsyncDepthInputs', keys=['img'] + depth_keys)]

dataset = dict(type=dataset_type, data_root=data_root, load_type='mv_image_based',
               data_prefix=dict(pts=raw_prefix, img=raw_prefix),
               metainfo=dict(classes=classes))
train_dataloader = dict(
    batch_size=4, num_workers=1, persistent_workers=True,
    sampler=dict(type='ResumableSampler', shuffle=True),
    dataset=dict(**dataset, ann_file=train_ann_file, pipeline=train_pipeline,
                 test_mode=False))
test_dataloader = dict(
    batch_size=1, num_workers=1, persistent_workers=True, drop_last=False,
    sampler=dict(type='DefaultSampler', shuffle=False),
    dataset=dict(**dataset, ann_file=test_ann_file, pipeline=test_pipeline,
                 test_mode=True))
val_dataloader = test_dataloader
# ann_file: unset, it follows the dataset's (engine/knobs.py)
test_evaluator = dict(type='AsyncDepthDetMetric')
val_evaluator = test_evaluator
