# Lift-Splat + AsyncDepth on SynthTown (Lyft layout): the baseline with the depth branch
# (ResNet-18 + FPN on the depth maps of 5 past traversals per camera, mean-pooled, its
# stride-8 level concatenated with the image features before the depth net).
_base_ = ['../lss/lss_r18-scratch_second_centerhead_1xb2-3000it_synthtown-lyft.py']
model = {{_base_.asyncdepth_model}}
train_dataloader = dict(dataset=dict(pipeline={{_base_.asyncdepth_train_pipeline}}))
test_dataloader = dict(dataset=dict(pipeline={{_base_.asyncdepth_test_pipeline}}))
val_dataloader = test_dataloader
