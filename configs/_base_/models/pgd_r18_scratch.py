# PGD with a ResNet-18 image backbone trained from random init (the CPU-sized SynthTown
# configs): mmdet3d's PGD is its FCOSMono3D detector with PGDHead (mmdet3d's
# _base_/models/pgd.py on its fcos3d.py), so this is the CPU FCOS3D (./fcos3d_r18_scratch.py,
# its deviations from the stock settings included) with the head swapped for PGDHead.
# PGD's additions, at mmdet3d's nuScenes PGD settings (the closest to Lyft's classes):
# the 2D box regression (pred_bbox2d, its 4 offsets weighted 0.2), the uncertainty-free
# SmoothL1 depth loss, and the probabilistic depth classifier, here on 0-60 m in 10 m bins
# (SynthTown annotates objects within 60 m; mmdet3d's nuScenes PGD uses 0-50 m). No
# geometric keypoints (pred_keypoints, mmdet3d's KITTI PGD only). As the CPU FCOS3D, no
# depth or size priors (base_depths / base_dims None: exp of the regression) and the
# head 64 wide, its depth-classifier convs included.
_base_ = ['./fcos3d_r18_scratch.py']

model = dict(
    bbox_head=dict(
        type='PGDHead',
        pred_bbox2d=True,
        pred_keypoints=False,
        group_reg_dims=(2, 1, 3, 1, 4),  # offset, depth, size, rot, bbox2d
        reg_branch=((_base_.head_width, ), ) * 5,
        use_depth_classifier=True,
        depth_branch=(_base_.head_width, ),
        depth_range=(0, 60),
        depth_unit=10,
        division='uniform',
        depth_bins=7,
        loss_depth=dict(type='mmdet.SmoothL1Loss', beta=1.0 / 9.0, loss_weight=1.0),
        bbox_coder=dict(type='PGDBBoxCoder', base_depths=None, base_dims=None,
                        code_size=7)),
    # the 7 box dims (offset, depth, size, rot) as the CPU FCOS3D (depth 0.2, as stage 1
    # of mmdet3d's FCOS3D); 0.2 for the 4 2D-box distances, as mmdet3d's nuScenes PGD
    train_cfg=dict(code_weight=[1.0, 1.0, 0.2, 1.0, 1.0, 1.0, 1.0, 0.2, 0.2, 0.2, 0.2]),
    test_cfg=dict(nms_pre=1000, nms_thr=0.8, score_thr=0.01, max_per_img=200))
