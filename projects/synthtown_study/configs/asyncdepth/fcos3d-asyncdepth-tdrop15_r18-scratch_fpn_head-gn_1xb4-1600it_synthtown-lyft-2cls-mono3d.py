# The demo's AsyncDepth run trained with traversal dropout (beyond the paper): 15% of the
# training samples load no past traversal, the others a random count from 1 to 5, so
# that the model learns the camera-only case too (a road without history).
_base_ = ['./fcos3d-asyncdepth_r18-scratch_fpn_head-gn_1xb4-1600it_synthtown-lyft-2cls-mono3d.py']
past_train = [dict(_base_.past_train[0], traversal_dropout=0.15), _base_.past_train[1]]
train_dataloader = dict(dataset=dict(pipeline=_base_.load_train + past_train + _base_.aug_train + _base_.render + _base_.pack_train))
