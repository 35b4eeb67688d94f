# SynthTown in the Ithaca365 layout for Lift-Splat: the Ithaca365 base with the image
# augmentation scaled to the 120 x 192 SynthTown images (resize [0.80, 0.92], test 0.86,
# crop to 96 x 160, bottom crop limit 0.1) and one loader worker.
# Data: tools/make_synthetic.py --preset demo --format ithaca365 --out data/synthtown-ithaca365
#       tools/create_data.py ithaca365 --root data/synthtown-ithaca365 --out data/ithaca365
_base_ = ['./ithaca365-lss.py']

raw_prefix = 'synthtown-ithaca365'
synthtown_aug = dict(final_hw=(96, 160), resize_lim=(0.80, 0.92), bot_pct_lim=(0.0, 0.1))
aug_train = [dict(_base_.aug_train[0], **synthtown_aug)] + _base_.aug_train[1:]
aug_test = [dict(_base_.aug_test[0], final_hw=(96, 160), resize_lim=(0.86, 0.86))]
train_pipeline, test_pipeline = (_base_.load_train + aug_train + _base_.pack_train,
                                 _base_.load_test + aug_test + _base_.pack_test)
prefix = dict(data_prefix=dict(pts=raw_prefix, img=raw_prefix))
train_dataloader = dict(num_workers=1, dataset=dict(prefix, pipeline=train_pipeline))
test_dataloader = val_dataloader = dict(num_workers=1, dataset=dict(prefix, pipeline=test_pipeline))
