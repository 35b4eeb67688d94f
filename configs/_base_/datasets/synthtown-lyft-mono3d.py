# SynthTown in the Lyft layout (docs/synthtown.md): the Lyft base on the synthetic world's
# folder, 4 samples per batch and one loader worker (the CPU configs).
# Data: tools/make_synthetic.py --preset demo --format lyft --out data/synthtown-lyft
#       tools/create_data.py lyft --root data/synthtown-lyft --out data/lyft-resplit
_base_ = ['./lyft-resplit-mono3d.py']
raw_prefix = 'synthtown-lyft/v1.01-train'
data = dict(data_prefix=dict(pts=raw_prefix, img=raw_prefix))
train_dataloader = dict(batch_size=4, num_workers=1, dataset=data)
test_dataloader = val_dataloader = dict(num_workers=1, dataset=data)
