"""Dense depth supervision (beyond the paper): the per-cell target, the loss, and the
shorthand that gives FCOS3D and FCOS3D + AsyncDepth the loss by config alone."""
import copy
import os.path as osp
import pickle

import numpy as np
import pytest
import torch
from conftest import REPO
from mmdet3d.registry import DATASETS, MODELS
from mmengine.config import Config
from mmengine.registry import init_default_scope
from mmengine.runner import Runner

from asyncdepth_plugin.engine import apply_shorthands
from asyncdepth_plugin.models import DenseDepthHead
from asyncdepth_plugin.ops import nearest_depth_per_cell

NAME = 'r18-scratch_fpn_head-gn_1xb4-3000it_synthtown-lyft-mono3d.py'
BASELINE = osp.join(REPO, 'configs', 'fcos3d', 'fcos3d_' + NAME)
ASYNCDEPTH = osp.join(REPO, 'configs', 'asyncdepth', 'fcos3d-asyncdepth_' + NAME)


def test_each_cell_takes_its_nearest_point_and_empty_cells_are_marked():
    depth = torch.full((1, 5, 7), -1.0)
    depth[0, 0, 0], depth[0, 1, 1] = 30.0, 12.0        # cell (0, 0): the nearer wins
    depth[0, 4, 6] = 7.0                               # the last, partial cell
    got = nearest_depth_per_cell(depth, (3, 4))        # cells of ceil(5/3) x ceil(7/4) = 2 x 2
    want = torch.full((1, 3, 4), -1.0)
    want[0, 0, 0], want[0, 2, 3] = 12.0, 7.0
    assert torch.equal(got, want)


def test_the_loss_pulls_the_prediction_to_the_target_and_survives_an_empty_batch():
    torch.manual_seed(0)
    head = DenseDepthHead(in_channels=8, feat_channels=8, init_depth=20.0)
    head.init_weights()
    feats = [torch.randn(2, 8, 4, 6), torch.randn(2, 8, 2, 3)]
    target = torch.full((2, 32, 48), -1.0)
    target[:, ::3, ::5] = 5.0                          # every cell has a point at 5 m
    first = head.loss(feats, target)['loss_dense_depth']
    # an untrained head says 20 m everywhere: |log 20 - log 5|
    assert first.item() == pytest.approx(torch.tensor(4.0).log().item(), abs=0.05)
    opt = torch.optim.SGD(head.parameters(), lr=0.1)
    for _ in range(30):
        opt.zero_grad()
        head.loss(feats, target)['loss_dense_depth'].backward()
        opt.step()
    assert head.loss(feats, target)['loss_dense_depth'].item() < 0.2 * first.item()

    empty = head.loss(feats, torch.full_like(target, -1.0))['loss_dense_depth']
    assert empty.item() == 0.0
    empty.backward()                                   # no unused parameters
    assert all(p.grad is not None for p in head.parameters())


def test_levels_out_of_range_are_refused():
    head = DenseDepthHead(in_channels=4, levels=(0, 5))
    with pytest.raises(IndexError, match=r'levels \[5\]'):
        head([torch.zeros(1, 4, 2, 2)] * 2)


def test_the_shorthand_sets_the_option_and_adds_the_target_to_training_only():
    cfg = _with(ASYNCDEPTH, depth_supervision=dict(loss_weight=0.5))
    assert cfg.model.type == 'AsyncDepthFCOSMono3D'                 # an option, no type swap
    assert cfg.model.depth_supervision == dict(type='DenseDepthHead', loss_weight=0.5)
    # the stock baseline gets the class defined with the loss
    assert _with(BASELINE, depth_supervision=dict()).model.type == 'DepthSupervisedFCOSMono3D'
    train = [t['type'] for t in cfg.train_dataloader.dataset.pipeline]
    assert train[-2:] == ['RenderDepthTarget', 'PackAsyncDepthInputs']
    assert 'depth_target' in cfg.train_dataloader.dataset.pipeline[-1]['keys']
    assert 'RenderDepthTarget' not in [t['type'] for t in cfg.test_dataloader.dataset.pipeline]
    again = apply_shorthands(copy.deepcopy(cfg), dict(depth_supervision=dict(loss_weight=0.5)))
    # applying twice changes nothing
    assert again.model == cfg.model
    assert again.train_dataloader == cfg.train_dataloader


def _with(path, **shorthands):
    return apply_shorthands(Config.fromfile(path), shorthands)


def test_the_target_is_the_nearest_point_of_the_current_scan_where_syncdepth_has_one(
        lyft_data_root):
    cfg = _with(ASYNCDEPTH, data_root=lyft_data_root, sync_depth=True,
                depth_supervision=dict())
    init_default_scope('mmdet3d')
    sample = DATASETS.build(cfg.train_dataloader.dataset)[0]
    target, sync = sample['inputs']['depth_target'], sample['inputs']['past_depth'][0]
    assert target.shape == sample['inputs']['img'].shape[-2:]
    # the same scan and projection: the same pixels; the nearest point instead of the
    # farthest where several share one
    assert torch.equal(target > 0, sync > 0) and (target > 0).sum() > 100
    assert (target <= sync).all()


def test_the_target_keeps_the_nearest_of_two_points_on_one_pixel(tmp_path):
    from asyncdepth_plugin.datasets.transforms import RenderDepthTarget
    path = tmp_path / 'scan.bin'
    # the LiDAR frame is the camera's: both points on the optical axis, 10 m and 20 m
    np.array([[0, 0, 20, 0], [0, 0, 10, 0], [1, 0, 10, 0]], np.float32).tofile(path)
    k = np.array([[10.0, 0, 8, 0], [0, 10.0, 8, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
    out = RenderDepthTarget()(dict(lidar_points=dict(lidar_path=str(path), num_pts_feats=4),
                                   lidar2cam=np.eye(4), cam2img=k, img_shape=(16, 16)))
    target = out['depth_target']
    assert target.shape == (16, 16)
    assert target[8, 8].item() == 10.0 and target[8, 9].item() == 10.0
    assert (target > 0).sum() == 2


@pytest.mark.parametrize('path', [BASELINE, ASYNCDEPTH], ids=['fcos3d', 'asyncdepth'])
def test_the_dense_loss_trains_the_features_the_head_sees(path, lyft_data_root, tmp_path):
    cfg = _with(path, data_root=lyft_data_root, depth_supervision=dict())
    cfg.val_dataloader = cfg.test_dataloader = cfg.val_evaluator = cfg.test_evaluator = None
    cfg.val_cfg = cfg.test_cfg = None
    cfg.work_dir = str(tmp_path)
    cfg.train_dataloader.update(batch_size=2, num_workers=0, persistent_workers=False)
    runner = Runner.from_cfg(cfg)
    model = runner.model
    assert type(model).__name__ == ('AsyncDepthFCOSMono3D' if path == ASYNCDEPTH
                                    else 'DepthSupervisedFCOSMono3D')
    batch = next(iter(runner.build_dataloader(runner.cfg.train_dataloader)))
    model.train()
    losses = model(**model.data_preprocessor(batch, True), mode='loss')
    assert {'loss_cls', 'loss_dense_depth'} <= set(losses)
    dense = losses['loss_dense_depth']
    assert torch.isfinite(dense) and dense.item() > 0
    dense.backward()
    grads = {n for n, p in model.named_parameters()
             if p.grad is not None and p.grad.abs().sum() > 0}
    assert any(n.startswith('neck.') for n in grads)
    assert not any(n.startswith('bbox_head.') for n in grads)   # the head is not in its path
    if path == ASYNCDEPTH:
        assert any(n.startswith('depth_featurizer.') for n in grads)
        # the tower sees the fused width (image 64 + depth 32)
        assert model.depth_supervision.tower[0].in_channels == 96
    # prediction needs no target, and the class survives pickling
    model.eval()
    with torch.no_grad():
        data = model.data_preprocessor(batch, False)
        data['inputs'].pop('depth_target')
        assert len(model(**data, mode='predict')) == 2
    assert type(pickle.loads(pickle.dumps(model))) is type(model)


def test_a_loss_without_the_target_names_the_fix():
    cfg = _with(BASELINE, depth_supervision=dict())
    init_default_scope('mmdet3d')
    model = MODELS.build(cfg.model)
    with pytest.raises(KeyError, match='RenderDepthTarget'):
        model.loss(dict(imgs=torch.zeros(1, 3, 32, 32)), [])


def test_the_removed_composing_types_name_their_replacements():
    init_default_scope('mmdet3d')
    for old, new in (('AsyncDepthDetector', 'AsyncDepthSMOKEMono3D'),
                     ('DepthSupervisedDetector', 'DepthSupervisedFCOSMono3D')):
        with pytest.raises(KeyError, match=new):
            MODELS.build(dict(type=old, base='SMOKEMono3D'))
