# Baseline: camera-only Lift-Splat at the authors' settings on lyft-resplit (Swin-T, 384 x
# 800, 118 depth bins, 0.4 m BEV, CenterHead). Its AsyncDepth twin:
# configs/asyncdepth/lss-asyncdepth_<same name>.
_base_ = ['../_base_/models/lss_swin-t.py', '../_base_/datasets/lyft-resplit-lss.py',
          '../_base_/schedules/adamw_20e_lss.py']
model = dict(point_cloud_range={{_base_.point_cloud_range}})
