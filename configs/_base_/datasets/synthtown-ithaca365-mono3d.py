# SynthTown in the Ithaca365 layout (the same places at later dates held out): the
# Ithaca365 base on the synthetic world's folder; CPU batch and loader as the Lyft layout.
# Data: tools/make_synthetic.py --preset demo --format ithaca365 --out data/synthtown-ithaca365
#       tools/create_data.py ithaca365 --root data/synthtown-ithaca365 --out data/ithaca365
_base_ = ['./ithaca365-mono3d.py']
raw_prefix = 'synthtown-ithaca365'
data = dict(data_prefix=dict(pts=raw_prefix, img=raw_prefix))
train_dataloader = dict(batch_size=4, num_workers=1, dataset=data)
test_dataloader = val_dataloader = dict(num_workers=1, dataset=data)
