"""FCOS3D + AsyncDepth by config alone: trains, validates with the paper's metric, and
predicts deterministically in test mode, on SynthTown tiny through the real Runner."""
import glob
import json
import os.path as osp

import torch
from conftest import REPO
from mmengine.config import Config
from mmengine.runner import Runner

from asyncdepth_plugin.engine import apply_shorthands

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
