# Lift-Splat + AsyncDepth at the authors' settings: the baseline with the depth branch
# (ResNet-18 + FPN 128 on raw metres, 5 traversals, mean-pooled), its stride-8 level
# concatenated with the image features before the depth net (256 + 128 = 384).
_base_ = ['../lss/lss_swin-t_second_centerhead_4xb2-20e_ithaca365.py']
model = {{_base_.asyncdepth_model}}
train_dataloader = dict(dataset=dict(pipeline={{_base_.asyncdepth_train_pipeline}}))
test_dataloader = dict(dataset=dict(pipeline={{_base_.asyncdepth_test_pipeline}}))
val_dataloader = test_dataloader
