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


def test_the_detector_class_survives_pickle_and_deepcopy(tmp_path):
    """``AsyncDepthSMOKEMono3D`` is a class defined in a file: pickle (and so
    multiprocessing, torch.save of a model) finds it, also in a fresh process."""
    import copy
    import pickle
    import subprocess
    import sys
    model = MODELS.build(Config.fromfile(CONFIG).model).eval()
    for clone in (pickle.loads(pickle.dumps(model)), copy.deepcopy(model)):
        assert type(clone) is type(model)
        for (n, a), (_, b) in zip(model.state_dict().items(), clone.state_dict().items()):
            assert torch.equal(a, b), n
    path = tmp_path / 'model.pkl'
    path.write_bytes(pickle.dumps(model))
    out = subprocess.run([sys.executable, '-c', (
        'import pickle, sys; m = pickle.load(open(sys.argv[1], "rb")); '
        'print(type(m).__module__, type(m).__name__)'), str(path)], cwd=REPO,
        capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-3000:]
    assert out.stdout.split() == ['asyncdepth_plugin.models.detectors', 'AsyncDepthSMOKEMono3D']
