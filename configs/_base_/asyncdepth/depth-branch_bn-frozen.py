# The authors' depth branch with the depth ResNet's BN affine frozen as well (BN weights
# and biases not trained; norm_eval keeps the statistics frozen in every variant): their
# Ithaca365 FCOS3D config (max_gen_mean_op_pretrained) has no "bn_grad", unlike their Lyft
# FCOS3D and both Lift-Splat configs. The paper does not say.
_base_ = ['./depth-branch.py']

depth_featurizers = dict(learned=dict(backbone=dict(norm_cfg=dict(requires_grad=False))))
depth_branch = dict(depth_featurizer=depth_featurizers['learned'])
