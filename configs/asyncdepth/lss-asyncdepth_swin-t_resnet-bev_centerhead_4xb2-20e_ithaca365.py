# Lift-Splat + AsyncDepth at the authors' settings (Ithaca365): the baseline with the depth
# branch (ResNet-18 + FPN 128 on raw metres, 5 traversals, mean-pooled), its stride-8 level
# concatenated with the image features before the depth net (256 + 128 = 384).
_base_ = ['../lss/lss_swin-t_resnet-bev_centerhead_4xb2-20e_ithaca365.py',
          '../_base_/asyncdepth/depth-branch.py', '../_base_/asyncdepth/past-traversals.py']
model = dict(_base_.depth_branch, type='AsyncDepthLSSDetector', fusion=_base_.lss_fusion)
# the authors' PointsRangeFilter on the past points before rendering: inside the
# point-cloud range (z in (-5, 3) m), in the augmented LiDAR frame
render = [dict(_base_.render[0], point_range=_base_.point_cloud_range)]
# training draws its traversals among the 10 best-ranked, as the authors' Ithaca365
# configs (LimitOrPadTraversals use_only_first_n=10)
past_train = [dict(_base_.past_train[0], top_k=10), _base_.past_train[1]]
train_dataloader = dict(dataset=dict(pipeline=_base_.load_train + past_train + _base_.aug_train + render + _base_.pack_train))
test_dataloader = val_dataloader = dict(dataset=dict(pipeline=_base_.load_test + _base_.past_test + _base_.aug_test + render + _base_.pack_test))
