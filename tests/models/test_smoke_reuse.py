"""SMOKE reuses the AsyncDepth branch: the SynthTown SMOKE baseline and its AsyncDepth twin
each train 2 iterations on the tiny SynthTown world and evaluate (test loop) through the
plugin's config loading and runner."""
import os.path as osp

import pytest
from conftest import REPO
from mmengine.config import Config

NAME = 'dla34_dlaneck_gn-all_1xb4-3000it_synthtown-lyft-mono3d.py'
CONFIGS = {'baseline': osp.join(REPO, 'configs', 'smoke', f'smoke_{NAME}'),
           'asyncdepth': osp.join(REPO, 'configs', 'asyncdepth', f'smoke-asyncdepth_{NAME}')}


def short_run_config(path: str, data_root: str, work_dir: str, iters: int = 2,
                     test_samples: int = 4, validate: bool = True) -> Config:
    """``path`` as the plugin's tools load it on ``data_root``, cut down for the suite:
    ``iters`` training iterations of 2 images, the test loop (and, with ``validate``, the
    val loop at the end of training) on the first ``test_samples`` test samples, every
    loader in the main process."""
    from mmengine.registry import init_default_scope

    from asyncdepth_plugin.engine import load_config
    init_default_scope('mmdet3d')
    cfg = load_config(path, {'data_root': data_root, 'train_cfg.max_iters': iters,
                             'train_cfg.val_interval': iters,
                             'train_dataloader.batch_size': 2,
                             'train_dataloader.num_workers': 0,
                             'train_dataloader.persistent_workers': False,
                             'test_dataloader.num_workers': 0,
                             'test_dataloader.persistent_workers': False,
                             'test_dataloader.dataset.indices': test_samples})
    if validate:
        cfg.val_dataloader = cfg.test_dataloader
    else:
        cfg.val_dataloader = cfg.val_cfg = cfg.val_evaluator = None
    cfg.work_dir = str(work_dir)
    return cfg


@pytest.mark.slow
@pytest.mark.parametrize('arm', sorted(CONFIGS))
def test_smoke_pair_trains_and_evaluates(arm, lyft_data_root, tmp_path):
    from asyncdepth_plugin.engine import build_runner
    runner = build_runner(short_run_config(CONFIGS[arm], lyft_data_root, tmp_path))
    assert type(runner.model).__name__ == ('AsyncDepthSMOKEMono3D' if arm == 'asyncdepth'
                                           else 'SMOKEMono3D')
    runner.train()
    metrics = runner.test()
    assert metrics and all(isinstance(k, str) for k in metrics), metrics
    assert any('mAP' in k or 'NDS' in k or 'AP' in k for k in metrics), sorted(metrics)
