"""What ``tools/train.py`` and ``tools/test.py`` do: the config loaded with their
arguments, mmengine's stock Runner built from it, then trained or tested.

The arguments are :mod:`.cli`'s (mmdet3d's flags); the config is loaded by
:func:`~asyncdepth_plugin.engine.load_config` (``--cfg-options`` and the shorthands of
:mod:`.shorthands`, a key that is neither a config key nor a shorthand refused).
``--launcher pytorch`` also works on CPU-only machines (gloo backend, see
:func:`asyncdepth_plugin.compat.init_cpu_distributed`).
"""
import logging
import os.path as osp
from typing import Optional

import torch
from mmengine.config import Config, ConfigDict
from mmengine.logging import print_log
from mmengine.registry import RUNNERS
from mmengine.runner import Runner

from ..compat import init_cpu_distributed
from .checkpoints import find_resumable_checkpoint
from .cli import TASKS, parse_test_args, parse_train_args
from .config_loading import load_config

__all__ = ['build_runner', 'apply_test_args', 'train_main', 'test_main']


def _load_cfg(args):
    cfg = load_config(args.config, args.cfg_options)
    if getattr(args, 'ceph', False):
        from mmdet3d.utils import replace_ceph_backend
        cfg = replace_ceph_backend(cfg)
    cfg.launcher = args.launcher
    if args.work_dir is not None:
        cfg.work_dir = args.work_dir
    elif cfg.get('work_dir', None) is None:
        cfg.work_dir = osp.join('./work_dirs', osp.splitext(osp.basename(args.config))[0])
    init_cpu_distributed(cfg, args.launcher)
    return cfg


def _apply_train_args(cfg, args, notes=None):
    """``args`` into ``cfg``; warnings about skipped checkpoints go to ``notes`` (a list)
    when given, else to the current logger."""
    if args.amp:
        if cfg.optim_wrapper.get('type', 'OptimWrapper') == 'AmpOptimWrapper':
            print_log('AMP training is already enabled in your config.', logger='current',
                      level=logging.WARNING)
        else:
            if cfg.optim_wrapper.get('type', 'OptimWrapper') != 'OptimWrapper':
                raise ValueError('--amp needs optim_wrapper.type OptimWrapper, got '
                                 f'{cfg.optim_wrapper.type!r}')
            cfg.optim_wrapper.type = 'AmpOptimWrapper'
            cfg.optim_wrapper.loss_scale = 'dynamic'
    if args.sync_bn != 'none':
        cfg.sync_bn = args.sync_bn
    if args.auto_scale_lr:
        if 'base_batch_size' not in cfg.get('auto_scale_lr', {}):
            raise RuntimeError('--auto-scale-lr needs auto_scale_lr.base_batch_size in the '
                               'config')
        cfg.auto_scale_lr.enable = True
    if args.resume is not None:
        # the newest complete checkpoint: incomplete / corrupt files are skipped, named
        # (the warnings are logged once the runner's logger exists, see train_main)
        ckpt = find_resumable_checkpoint(
            cfg.work_dir, explicit=None if args.resume == 'auto' else args.resume,
            warn=None if notes is None else notes.append)
        cfg.resume = ckpt is not None
        cfg.load_from = ckpt
    return cfg


def apply_test_args(cfg: Config, args) -> Config:
    """The test flags into ``cfg``, as mmdet3d's ``tools/test.py`` applies them:
    ``--show`` / ``--show-dir`` turn on the visualization hook (with ``--task``,
    ``--score-thr``, ``--wait-time``), ``--tta`` wraps the model in the config's
    ``tta_model`` and tests with its ``tta_pipeline``.

    Raises:
        KeyError: ``--show`` / ``--show-dir`` without a visualization hook or ``--task``,
            ``--tta`` without ``tta_model`` / ``tta_pipeline``, naming what is missing.
    """
    if args.show or args.show_dir:
        hook = cfg.get('default_hooks', {}).get('visualization')
        if hook is None:
            raise KeyError('--show / --show-dir need default_hooks.visualization (e.g. '
                           "dict(type='Det3DVisualizationHook')) in the config")
        if args.task not in TASKS:
            raise KeyError(f'--show / --show-dir need --task, one of {", ".join(TASKS)}')
        hook['draw'] = True
        if args.show:
            hook['show'] = True
            hook['wait_time'] = args.wait_time
        if args.show_dir:
            hook['test_out_dir'] = args.show_dir
        hook['vis_task'] = args.task
        hook['score_thr'] = args.score_thr
    if args.tta:
        missing = [k for k in ('tta_model', 'tta_pipeline') if k not in cfg]
        if missing:
            raise KeyError(f'--tta needs {" and ".join(missing)} in the config')
        cfg.test_dataloader.dataset.pipeline = cfg.tta_pipeline
        cfg.model = ConfigDict(**cfg.tta_model, module=cfg.model)
    return cfg


def build_runner(cfg: Config) -> Runner:
    """The Runner of ``cfg``: mmengine's stock one (``Runner.from_cfg``), or the
    registered runner a ``runner_type`` names (as mmdet3d's tools build it)."""
    if 'runner_type' in cfg:
        return RUNNERS.build(cfg)
    return Runner.from_cfg(cfg)


def train_main(argv: Optional[list] = None) -> Runner:
    """Entry point of ``tools/train.py``: parse ``argv`` (``sys.argv[1:]`` when None),
    build the Runner and train; returns the Runner."""
    args = parse_train_args(argv)
    notes = []
    cfg = _apply_train_args(_load_cfg(args), args, notes)
    runner = build_runner(cfg)
    for note in notes:
        runner.logger.warning(note)
    runner.train()
    _log_traversal_summary(runner, [('train_dataloader', 'trained on'),
                                    ('val_dataloader', 'validated')])
    _end_distributed()
    return runner


def test_main(argv: Optional[list] = None) -> dict:
    """Entry point of ``tools/test.py``: parse ``argv`` (``sys.argv[1:]`` when None),
    build the Runner with the checkpoint and test; returns the metrics."""
    args = parse_test_args(argv)
    if not osp.isfile(args.checkpoint):
        raise FileNotFoundError(f'checkpoint {args.checkpoint!r} not found')
    cfg = _load_cfg(args)
    cfg.load_from = args.checkpoint
    cfg = apply_test_args(cfg, args)
    runner = build_runner(cfg)
    metrics = runner.test()
    _log_traversal_summary(runner, [('test_dataloader', 'evaluated')])
    _end_distributed()
    return metrics


def _log_traversal_summary(runner: Runner, loaders) -> None:
    """The run's summary of samples without past traversals (datasets/info_checks.py)."""
    from ..datasets.info_checks import traversal_summary
    for name, what in loaders:
        try:
            loader = getattr(runner, name)
        except (RuntimeError, AttributeError, TypeError):     # no such loop in this run
            continue
        line = traversal_summary(getattr(loader, 'dataset', None), what)
        if line is not None:
            runner.logger.info(f'Summary: {line}')


def _end_distributed():
    """End the process group (if any) before exit, every rank at once: left to the
    interpreter's teardown, or destroyed while another rank still communicates, gloo's
    threads can abort a finished run (SIGABRT)."""
    if torch.distributed.is_available() and torch.distributed.is_initialized():
        torch.distributed.barrier()
        torch.distributed.destroy_process_group()
