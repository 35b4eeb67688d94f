# Real Ithaca365 (cars and pedestrians; the evaluation keeps boxes visible in cam0 and
# accurately localised frames only): the SynthTown Ithaca365-layout settings with the real
# data's folder (knob raw_prefix) and 2 samples per GPU.
# Data: tools/create_data.py ithaca365 --root data/ithaca365-raw --out data/ithaca365
#       (offsets {0, 10, 20} m as the paper; --offsets 0 20 40 for the authors' configs)
_base_ = ['./synthtown-ithaca365-mono3d.py']

raw_prefix = 'ithaca365-raw'
train_dataloader = dict(batch_size=2, num_workers=2)
test_dataloader = dict(num_workers=2)
val_dataloader = test_dataloader
