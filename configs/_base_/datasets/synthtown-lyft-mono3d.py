# SynthTown in the Lyft layout (docs/synthtown.md): the Lyft base on the synthetic world's
# folder and a prepared folder of its own (synthtown-lyft-resplit, never the real data's
# lyft-resplit), 4 samples per batch and one loader worker (the CPU configs).
# Data: tools/make_synthetic.py --preset demo --format lyft --out data/synthtown-lyft
#       tools/create_data.py lyft --root data/synthtown-lyft --out data/synthtown-lyft-resplit
_base_ = ['./lyft-resplit-mono3d.py']
raw_prefix = 'synthtown-lyft/v1.01-train'
train_ann_file = 'synthtown-lyft-resplit/lyft_infos_train.pkl'
test_ann_file = 'synthtown-lyft-resplit/lyft_infos_test.pkl'
data = dict(data_prefix=dict(pts=raw_prefix, img=raw_prefix))
train_dataloader = dict(batch_size=4, num_workers=1,
                        dataset=dict(data, ann_file=train_ann_file))
test_dataloader = val_dataloader = dict(num_workers=1, dataset=dict(data, ann_file=test_ann_file))
# SynthTown's Lyft-layout tables hold -1 point counts like the real ones; the counts of
# the keyframe sweep decide what is evaluated (the SynthTown study's protocol: boxes no
# LiDAR point hits are left out), not the authors' 'annotation' rule, which would
# evaluate every annotated box in range.
test_evaluator = dict(ann_file=_base_.data_root + test_ann_file, gt_point_counts='counted')
val_evaluator = test_evaluator
