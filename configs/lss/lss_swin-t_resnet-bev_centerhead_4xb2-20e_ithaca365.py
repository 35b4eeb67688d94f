# Baseline: camera-only Lift-Splat at the authors' settings on Ithaca365 (two front
# cameras, 384 x 896, the forward range, car and pedestrian). Its AsyncDepth twin:
# configs/asyncdepth/lss-asyncdepth_<same name>.
_base_ = ['../_base_/models/lss_swin-t.py', '../_base_/datasets/ithaca365-lss.py',
          '../_base_/schedules/adamw_20e_lss.py']
model = dict(point_cloud_range={{_base_.point_cloud_range}},
             bbox_head=dict(tasks=[dict(num_class=1, class_names=['car']),
                                   dict(num_class=1, class_names=['pedestrian'])]),
             test_cfg=dict(min_radius=[4, 0.85]))
