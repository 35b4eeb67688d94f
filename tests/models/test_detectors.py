"""The AsyncDepth detectors by config alone: FCOS3D + AsyncDepth trains, validates with the
paper's metric and predicts deterministically in test mode (SynthTown tiny, the stock
Runner); the branch on a second stock detector (SMOKE); the classes survive pickling."""
import glob
import json
import os.path as osp

import torch
from conftest import REPO
from mmdet3d.registry import MODELS
from mmengine.config import Config
from mmengine.runner import Runner

from asyncdepth_plugin.engine import apply_shorthands

SMOKE = osp.join(REPO, 'configs', 'asyncdepth',
                 'smoke-asyncdepth_dla34_dlaneck_gn-all_kitti-mono3d.py')
CONFIG = osp.join(REPO, 'configs', 'asyncdepth', 'fcos3d-asyncdepth_r18-scratch_fpn_head-'
                  'gn_1xb4-3000it_synthtown-lyft-mono3d.py')


def runner_of(cfg, work_dir, data_root, **shorthands):
    """The stock runner for ``cfg`` on ``data_root`` (shorthands as --cfg-options)."""
    cfg = apply_shorthands(cfg, dict(data_root=data_root, **shorthands))
    cfg.work_dir = str(work_dir)
    cfg.train_dataloader.update(batch_size=2, num_workers=0, persistent_workers=False)
    for name in ('val_dataloader', 'test_dataloader'):
        cfg[name].update(num_workers=0, persistent_workers=False)
    return Runner.from_cfg(cfg)


def first_training_batch(cfg, work_dir, data_root):
    """The config's model (train-only runner) and its first training batch."""
    cfg.val_dataloader = cfg.test_dataloader = cfg.val_evaluator = cfg.test_evaluator = None
    cfg.val_cfg = cfg.test_cfg = None
    cfg = apply_shorthands(cfg, dict(data_root=data_root))
    cfg.work_dir = str(work_dir)
    cfg.train_dataloader.update(batch_size=2, num_workers=0, persistent_workers=False)
    runner = Runner.from_cfg(cfg)
    return runner.model, next(iter(runner.build_dataloader(runner.cfg.train_dataloader)))


def test_trains_evaluates_and_predicts(lyft_data_root, tmp_path):
    cfg = Config.fromfile(CONFIG)
    cfg.val_evaluator.camera_merge = dict(nms_thr=0.05, score_thr=0.0, max_num=500)
    cfg.model.test_cfg.score_thr = 0.0
    cfg.default_hooks.checkpoint.interval = 2
    runner = runner_of(cfg, tmp_path, lyft_data_root, max_iters=2)
    # validate on a few frames only: 12 camera samples = 2 frames x 6 cameras
    runner._val_dataloader['dataset']['indices'] = 12
    before = {n: p.detach().clone() for n, p in runner.model.named_parameters()}
    stats = {n: b.clone() for n, b in runner.model.named_buffers() if 'running_mean' in n}
    runner.train()
    model = runner.model
    changed = {n for n, p in model.named_parameters() if not torch.equal(before[n], p)}
    assert any(n.startswith('depth_featurizer.') for n in changed)
    assert any(n.startswith('bbox_head.') for n in changed)
    # every stage trains from random init, BN included (the random-init recipe)
    assert any(n.startswith('backbone.conv1.') for n in changed)
    assert any(n.startswith('backbone.bn1.') for n in changed)
    moved = {n for n, b in model.named_buffers() if n in stats and not torch.equal(stats[n], b)}
    assert {'backbone.bn1.running_mean', 'depth_featurizer.backbone.bn1.running_mean'} <= moved
    assert model.bbox_head.cls_convs[0].conv.in_channels == 96    # image neck 64 + depth branch 32
    reports = glob.glob(osp.join(str(tmp_path), '*', 'asyncdepth_eval', 'metrics.json'))
    assert len(reports) == 1
    res = json.load(open(reports[0]))
    assert sum(res['num_pred']['0-50'].values()) > 0
    assert set(res['AP']['0-50']) == {'car', 'truck', 'bus', 'bicycle', 'pedestrian'}

    batch = next(iter(runner.val_dataloader))
    model.eval()
    with torch.no_grad():
        data = model.data_preprocessor(batch, False)
        assert data['inputs']['past_depth'].shape[:2] == (1, 5)
        assert data['inputs']['past_depth'].shape[-2:] == data['inputs']['imgs'].shape[-2:]
        a = model(**data, mode='predict')
        b = model(**model.data_preprocessor(batch, False), mode='predict')
    assert torch.equal(a[0].pred_instances_3d.bboxes_3d.tensor,
                       b[0].pred_instances_3d.bboxes_3d.tensor)
    assert len(a[0].pred_instances_3d.scores_3d) > 0


def test_a_batch_without_any_traversal_trains(lyft_data_root, tmp_path):
    model, batch = first_training_batch(Config.fromfile(CONFIG), tmp_path, lyft_data_root)
    inputs = batch['inputs']
    inputs['past_depth'] = [torch.full_like(d, -1.0) for d in inputs['past_depth']]
    inputs['past_mask'] = [torch.zeros_like(m) for m in inputs['past_mask']]
    model.train()
    losses = model(**model.data_preprocessor(batch, True), mode='loss')
    total = sum(v for k, v in losses.items() if 'loss' in k)
    assert torch.isfinite(total)
    total.backward()
    assert model.bbox_head.conv_cls.weight.grad.abs().sum() > 0


def test_synthtown_ithaca_config_trains_on_past_depth(ithaca_data_root, tmp_path):
    cfg = Config.fromfile(CONFIG.replace('synthtown-lyft', 'synthtown-ithaca365'))
    assert cfg.train_dataloader.dataset.type == 'Ithaca365Dataset'
    assert cfg.model.bbox_head.num_classes == 2
    assert cfg.val_evaluator.visible_camera == 'cam0'
    model, batch = first_training_batch(cfg, tmp_path, ithaca_data_root)
    data = model.data_preprocessor(batch, True)
    depth, mask = data['inputs']['past_depth'], data['inputs']['past_mask']
    assert depth.shape[:2] == (2, 5) and depth.shape[-2:] == data['inputs']['imgs'].shape[-2:]
    assert mask.any() and (depth[mask] > 0).sum() > 100
    model.train()
    losses = model(**data, mode='loss')
    total = sum(v for k, v in losses.items() if 'loss' in k)
    assert torch.isfinite(total)
    total.backward()
    assert model.depth_featurizer.backbone.conv1.weight.grad.abs().sum() > 0


def test_smoke_with_asyncdepth_by_config():
    cfg = Config.fromfile(SMOKE)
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
    model = MODELS.build(Config.fromfile(SMOKE).model).eval()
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
