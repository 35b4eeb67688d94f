# Lift-Splat + AsyncDepth on SynthTown (Ithaca365 layout): the baseline with the depth
# branch, fused before the depth net.
_base_ = ['../lss/lss_r18-scratch_second_centerhead_1xb2-3000it_synthtown-ithaca365.py']
model = {{_base_.asyncdepth_model}}
train_dataloader = dict(dataset=dict(pipeline={{_base_.asyncdepth_train_pipeline}}))
test_dataloader = dict(dataset=dict(pipeline={{_base_.asyncdepth_test_pipeline}}))
val_dataloader = test_dataloader
