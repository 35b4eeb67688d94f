# Baseline: camera-only Lift-Splat on SynthTown (Ithaca365 layout: the two front
# cameras, the forward range [0, 51.2] x [-25.6, 25.6] m, car and pedestrian), CPU-sized.
# Its AsyncDepth twin is configs/asyncdepth/lss-asyncdepth_<same name>.
_base_ = ['../_base_/models/lss_r18_scratch.py',
          '../_base_/datasets/synthtown-ithaca365-lss.py',
          '../_base_/schedules/adamw_iters.py']
model = dict(point_cloud_range={{_base_.point_cloud_range}},
             bbox_head=dict(tasks=[dict(num_class=1, class_names=['car']),
                                   dict(num_class=1, class_names=['pedestrian'])]),
             test_cfg=dict(min_radius=[4, 0.85]))
