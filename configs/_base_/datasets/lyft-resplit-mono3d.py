# Real Lyft L5, geographic re-split (y = 1000 m), monocular samples at full resolution
# (no resize, as the authors), random flip: the SynthTown Lyft-layout settings with the
# real data's folder (knob raw_prefix) and 2 samples per GPU.
# Data: tools/create_data.py lyft --root data/lyft --out data/lyft-resplit
_base_ = ['./synthtown-lyft-mono3d.py']

raw_prefix = 'lyft/v1.01-train'
train_dataloader = dict(batch_size=2, num_workers=2)
test_dataloader = dict(num_workers=2)
val_dataloader = test_dataloader
