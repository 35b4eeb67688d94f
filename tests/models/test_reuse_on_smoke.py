"""The AsyncDepth branch on a second stock detector (SMOKE) by config alone."""
import os.path as osp

import torch
from conftest import REPO
from mmdet3d.registry import MODELS
from mmengine.config import Config

CONFIG = osp.join(REPO, 'configs', 'asyncdepth',
                  'smoke-asyncdepth_dla34_dlaneck_gn-all_kitti-mono3d.py')


def test_smoke_with_asyncdepth_by_config():
    cfg = Config.fromfile(CONFIG)
    model = MODELS.build(cfg.model).eval()
    assert type(model).__name__ == 'AsyncDepthSMOKEMono3D'
    from mmdet3d.models.detectors import SMOKEMono3D
    assert isinstance(model, SMOKEMono3D)
    imgs = torch.rand(1, 3, 96, 128)
    depth = torch.full((1, 3, 96, 128), -1.0)
    depth[:, :, 50:] = 12.0
    mask = torch.tensor([[True, True, False]])
    with torch.no_grad():
        feats = model.extract_feat(dict(imgs=imgs, past_depth=depth, past_mask=mask))
        assert len(feats) == 1 and feats[0].shape == (1, 128, 24, 32)
        heat_a = model.bbox_head(feats)[0][0]
        depth2 = depth.clone()
        depth2[:, :, 50:] = 40.0
        heat_b = model.bbox_head(model.extract_feat(
            dict(imgs=imgs, past_depth=depth2, past_mask=mask)))[0][0]
    assert heat_a.shape == heat_b.shape and not torch.allclose(heat_a, heat_b)
