# SynthTown in the Lyft layout for Lift-Splat: the Lyft base with the image augmentation
# scaled to the 128 x 153 SynthTown images (resize [0.80, 0.92], test 0.86, crop to
# 96 x 128, bottom crop limit 0.1) and one loader worker.
# Prepared data in a folder of its own (synthtown-lyft-resplit, never the real lyft-resplit).
# Data: tools/make_synthetic.py --preset demo --format lyft --out data/synthtown-lyft
#       tools/create_data.py lyft --root data/synthtown-lyft --out data/synthtown-lyft-resplit
_base_ = ['./lyft-resplit-lss.py']

raw_prefix = 'synthtown-lyft/v1.01-train'
train_ann_file = 'synthtown-lyft-resplit/lyft_infos_train.pkl'
test_ann_file = 'synthtown-lyft-resplit/lyft_infos_test.pkl'
img_aug = dict(final_hw=(96, 128), resize_lim=(0.80, 0.92), bot_pct_lim=(0.0, 0.1))
aug_train = [dict(_base_.aug_train[0], **img_aug)] + _base_.aug_train[1:]
aug_test = [dict(_base_.aug_test[0], final_hw=img_aug['final_hw'], resize_lim=(0.86, 0.86),
                 bot_pct_lim=(0.0, 0.0))]
train_pipeline = _base_.load_train + aug_train + _base_.pack_train
test_pipeline = _base_.load_test + aug_test + _base_.pack_test
data = dict(data_prefix=dict(pts=raw_prefix, img=raw_prefix))
train_dataloader = dict(num_workers=1, dataset=dict(data, ann_file=train_ann_file,
                                                    pipeline=train_pipeline))
test_dataloader = val_dataloader = dict(num_workers=1, dataset=dict(data, ann_file=test_ann_file,
                                                                    pipeline=test_pipeline))
# SynthTown's Lyft-layout tables hold -1 point counts like the real ones; the counts of
# the keyframe sweep decide what is evaluated (the SynthTown study's protocol: boxes no
# LiDAR point hits are left out), not the authors' 'annotation' rule, which would
# evaluate every annotated box in range.
test_evaluator = dict(ann_file=_base_.data_root + test_ann_file, gt_point_counts='counted')
val_evaluator = test_evaluator
