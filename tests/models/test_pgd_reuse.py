"""PGD reuses the AsyncDepth branch: mmdet3d's PGD (its FCOSMono3D detector with PGDHead)
on SynthTown, baseline and AsyncDepth twin, each built through mmdet3d's registry (the
two models differ by the depth branch alone), and, in the slow tests, trained 2
iterations on the tiny SynthTown world by the plugin's runner and evaluated with the
plugin's metric."""
import math
import os.path as osp

import pytest
import torch
from conftest import REPO
from mmengine.hooks import Hook
from test_smoke_reuse import short_run_config

NAME = 'r18-scratch_fpn_head-gn_1xb4-3000it_synthtown-lyft-mono3d.py'
CONFIGS = {'baseline': osp.join(REPO, 'configs', 'pgd', f'pgd_{NAME}'),
           'asyncdepth': osp.join(REPO, 'configs', 'asyncdepth', f'pgd-asyncdepth_{NAME}')}
BRANCH = ('depth_featurizer.', 'fusion.')
# the losses only PGDHead adds to FCOS3D's (2D boxes and their consistency with the
# projected 3D boxes)
PGD_LOSSES = {'loss_bbox2d', 'loss_consistency'}
CLASSES = ('car', 'truck', 'bus', 'bicycle', 'pedestrian')


class Record(Hook):
    """The parameters when training starts, each iteration's losses, and the norm of the
    first gradient each parameter receives."""

    def before_train(self, runner) -> None:
        model = runner.model
        self.start = {k: p.detach().clone() for k, p in model.named_parameters()}
        self.grads, self.losses = {}, []
        self.handles = [p.register_hook(self._keep(k)) for k, p in model.named_parameters()
                        if p.requires_grad]

    def _keep(self, name):
        def keep(grad):
            self.grads.setdefault(name, float(grad.norm()))
        return keep

    def after_train_iter(self, runner, batch_idx, data_batch=None, outputs=None) -> None:
        self.losses.append({k: float(v.detach()) for k, v in outputs.items()})

    def after_train(self, runner) -> None:
        for h in self.handles:
            h.remove()


@pytest.fixture(scope='module')
def models():
    """arm -> the config's model, built by mmdet3d's MODELS registry (no data needed)."""
    from mmdet3d.registry import MODELS
    from mmengine.config import Config
    from mmengine.registry import init_default_scope
    init_default_scope('mmdet3d')
    torch.manual_seed(0)
    return {arm: MODELS.build(Config.fromfile(path).model) for arm, path in CONFIGS.items()}


@pytest.fixture(scope='module')
def runs(lyft_data_root, tmp_path_factory):
    """arm -> (runner, Record, test metrics), each arm trained and evaluated once."""
    from asyncdepth_plugin.engine import build_runner
    out = {}
    for arm, path in CONFIGS.items():
        # seconds saved: no val loop (the test loop evaluates), no last checkpoint, 2 test
        # samples, no PR-curve pictures, and a small NMS (a random model scores every
        # location)
        cfg = short_run_config(path, lyft_data_root, tmp_path_factory.mktemp(f'pgd_{arm}'),
                               test_samples=2, validate=False)
        cfg.default_hooks.checkpoint.save_last = False
        cfg.test_evaluator.plot_curves = False
        cfg.model.test_cfg.update(nms_pre=50, max_per_img=10)
        runner = build_runner(cfg)
        record = Record()
        runner.register_hook(record, priority='LOWEST')
        runner.train()
        out[arm] = runner, record, runner.test()
    return out


def test_both_are_mmdet3d_pgd(models):
    from mmdet3d.models.dense_heads import PGDHead
    from mmdet3d.models.detectors import FCOSMono3D

    from asyncdepth_plugin.models import AsyncDepthFCOSMono3D
    base, ad = models['baseline'], models['asyncdepth']
    assert type(base) is FCOSMono3D and type(ad) is AsyncDepthFCOSMono3D
    for model in (base, ad):
        assert type(model.bbox_head) is PGDHead
        assert type(model.bbox_head.bbox_coder).__name__ == 'PGDBBoxCoder'
        assert model.bbox_head.pred_bbox2d and model.bbox_head.use_depth_classifier
    # the head reads the image FPN (64) and, in the twin, the depth FPN (32) beside it
    assert base.bbox_head.in_channels == 64 and ad.bbox_head.in_channels == 64 + 32


@pytest.mark.slow
@pytest.mark.parametrize('arm', sorted(CONFIGS))
def test_training_runs_pgd_s_losses_and_moves_the_weights(runs, arm):
    runner, record, _ = runs[arm]
    assert len(record.losses) == 2
    for losses in record.losses:
        assert PGD_LOSSES <= set(losses), sorted(losses)
        assert all(math.isfinite(v) for v in losses.values()), losses
    now = dict(runner.model.named_parameters())
    moved = {k for k, p in now.items() if not torch.equal(p.detach(), record.start[k])}
    for part in ('backbone.', 'neck.', 'bbox_head.'):
        assert any(k.startswith(part) for k in moved), f'{arm}: no {part} weight moved'
    # PGD's own layers: the depth classifier and the 2D-box regression
    assert any(k.startswith('bbox_head.conv_depth_cls') for k in moved), arm
    assert any(k.startswith('bbox_head.conv_regs.4') for k in moved), arm


@pytest.mark.slow
def test_the_depth_branch_is_trained(runs):
    model = runs['asyncdepth'][0].model
    _, record, _ = runs['asyncdepth']
    names = [k for k, p in model.named_parameters() if k.startswith('depth_featurizer.')]
    assert names
    got = {k: record.grads.get(k) for k in names}
    assert all(g is not None and math.isfinite(g) for g in got.values()), got
    assert sum(got.values()) > 0, got
    # the depth ResNet's stem and the depth FPN got nonzero gradients
    for part in ('depth_featurizer.backbone.conv1.', 'depth_featurizer.neck.'):
        assert any(got[k] > 0 for k in names if k.startswith(part)), part
    assert not any(k.startswith(BRANCH) for k in runs['baseline'][0].model.state_dict())


@pytest.mark.slow
@pytest.mark.parametrize('arm', sorted(CONFIGS))
def test_the_plugin_metric_scores_the_test_loop(runs, arm):
    runner, _, metrics = runs[arm]
    assert [type(m).__name__ for m in runner.test_evaluator.metrics] == ['AsyncDepthDetMetric']
    keys = {k.split('/')[-1] for k in metrics}
    assert {'mAP', 'DS'} <= keys, sorted(keys)
    for c in CLASSES:
        assert any(k.startswith(f'{c}_AP_') for k in keys), (c, sorted(keys))
    assert all(math.isfinite(v) and v >= 0 for v in metrics.values()), metrics


def test_the_models_differ_by_the_depth_branch_only(models):
    """Same weights apart from the branch; the head's first convs read 64 + 32 channels
    instead of 64, nothing else changes shape."""
    base, ad = (models[arm].state_dict() for arm in ('baseline', 'asyncdepth'))
    own = {k for k in ad if not k.startswith(BRANCH)}
    assert own == set(base)
    assert {k for k in ad if k.startswith(BRANCH)}
    widened = {k for k in own if ad[k].shape != base[k].shape}
    assert widened == {'bbox_head.cls_convs.0.conv.weight',
                       'bbox_head.reg_convs.0.conv.weight'}, sorted(widened)
    for k in widened:
        assert ad[k].shape[1] == base[k].shape[1] + 32
        assert ad[k].shape[:1] + ad[k].shape[2:] == base[k].shape[:1] + base[k].shape[2:]
