"""A run killed at iteration k and resumed replays the uninterrupted run: the same samples
(a sample without boxes replaced by the same other one), the same random augmentation
(flip, traversal choice and count under traversal dropout, pose noise) and the same
losses, to the last digit on CPU."""
import os.path as osp

import torch
from conftest import REPO
from mmdet3d.registry import HOOKS
from mmengine.hooks import Hook
from mmengine.runner import Runner

from asyncdepth_plugin.engine import ResumableSampler, load_config

CONFIG = osp.join(REPO, 'configs', 'asyncdepth', 'fcos3d-asyncdepth_r18-scratch_fpn_head-'
                  'gn_1xb4-3000it_synthtown-lyft-mono3d.py')


class _Killed(Exception):
    pass


@HOOKS.register_module(force=True)
class _RecordBatches(Hook):
    """Test helper: per iteration the samples' images, digests of what the pipeline made
    of them and the losses; raises (a kill) after iteration ``stop_at`` is checkpointed."""

    priority = 'LOWEST'                  # after the checkpoint hook

    def __init__(self, stop_at=None):
        self.stop_at, self.rows = stop_at, []

    def after_train_iter(self, runner, batch_idx, data_batch=None, outputs=None):
        inputs = data_batch['inputs']
        self.rows.append(dict(
            iter=runner.iter,
            images=[s.img_path if isinstance(s.img_path, str) else s.img_path[0]
                    for s in data_batch['data_samples']],
            image_sums=[int(t.to(torch.int64).sum()) for t in inputs['img']],
            depth_sums=[float(t.double().sum()) for t in inputs['past_depth']],
            boxes=[s.gt_instances_3d.bboxes_3d.tensor.double().sum().item()
                   for s in data_batch['data_samples']],
            losses={k: float(v.detach()) for k, v in outputs.items()}))
        if self.stop_at is not None and runner.iter + 1 == self.stop_at:
            raise _Killed


def _train(work_dir, data_root, stop_at=None, resume=False):
    cfg = load_config(CONFIG, dict(
        data_root=data_root, max_iters=5,
        train_past_noise=dict(sigma_t=0.5, sigma_r=2.0, seed=None),    # pose noise on too
        traversal_dropout=0.4))               # and the random traversal counts
    for name in ('val_dataloader', 'test_dataloader', 'val_evaluator', 'test_evaluator',
                 'val_cfg', 'test_cfg'):
        cfg[name] = None
    cfg.work_dir = str(work_dir)
    cfg.resume = resume
    cfg.default_hooks.checkpoint.update(interval=1, max_keep_ckpts=1)
    cfg.default_hooks.logger.interval = 1
    cfg.custom_hooks = [dict(type='_RecordBatches', stop_at=stop_at)]
    # small images; flip (0.5) and the random traversal choice as in the config; one
    # persistent worker process, as the config loads
    for t in cfg.train_dataloader.dataset.pipeline:
        if t['type'] == 'Resize3D':
            t['scale_factor'] = 0.5
    assert any(t['type'] == 'RandomFlip3D' and t['flip_ratio_bev_horizontal'] == 0.5
               for t in cfg.train_dataloader.dataset.pipeline)
    assert cfg.train_dataloader.dataset.get('filter_empty_gt', True)
    cfg.train_dataloader.update(batch_size=2, num_workers=1, persistent_workers=True)
    runner = Runner.from_cfg(cfg)
    try:
        runner.train()
    except _Killed:
        pass
    hook = next(h for h in runner.hooks if isinstance(h, _RecordBatches))
    return hook.rows, runner


def test_a_resumed_run_replays_the_uninterrupted_one(lyft_data_root, tmp_path):
    # killed after iteration 3: not a multiple of what the data worker prefetches (2
    # batches), whose draws a restarted worker would otherwise happen to repeat
    full, runner = _train(tmp_path / 'full', lyft_data_root)
    first, _ = _train(tmp_path / 'killed', lyft_data_root, stop_at=3)
    assert (tmp_path / 'killed' / 'iter_3.pth').is_file()
    rest, _ = _train(tmp_path / 'killed', lyft_data_root, resume=True)
    assert [r['iter'] for r in full] == [0, 1, 2, 3, 4]
    assert [r['iter'] for r in rest] == [3, 4]
    assert first == full[:3]
    for got, want in zip(rest, full[3:]):
        assert got['images'] == want['images'], got['iter']
        assert got['image_sums'] == want['image_sums'] and got['boxes'] == want['boxes']
        assert got['depth_sums'] == want['depth_sums']
        assert got['losses'] == want['losses'], (got['iter'], got['losses'], want['losses'])

    # the data really has samples without boxes, replaced after the resume: the images
    # trained on are not all those the sampler handed out
    dataset = runner.train_dataloader.dataset
    order = list(ResumableSampler(dataset, shuffle=True, seed=runner.seed))
    handed = [dataset.get_data_info(i)['images'] for i in order[:10]]
    handed = [next(iter(imgs.values()))['img_path'] for imgs in handed]
    trained = [p for r in full for p in r['images']]
    assert any(a != b for a, b in zip(handed[6:], trained[6:])), (handed, trained)
