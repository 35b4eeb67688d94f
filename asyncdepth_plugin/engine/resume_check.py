"""Refusing to resume a run whose settings changed since the checkpoint.

A resumed iteration-based run continues by position (:mod:`.train_loop`): iteration k is
batch ``k % B`` of epoch ``k // B``. That is the uninterrupted run only if the batch size,
the number of ranks, the dataset and the sampler's seed are those of the checkpoint; and
mmengine restores the optimizer's and the schedulers' state, so a changed optimizer or
schedule (another ``max_iters`` moves the cosine's end) is silently replaced by the old
one, and a changed model or training pipeline trains on from weights made by another.

Every checkpoint of :class:`~.checkpoints.AtomicCheckpointHook` records these settings
(``meta.run_settings``, :func:`run_settings`). On ``--resume`` they are compared with the
run's (:func:`resume_differences`); a difference is refused, naming each, unless the
config sets ``allow_changed_resume=True`` (``--cfg-options allow_changed_resume=True``),
which resumes and logs, per difference, what no longer replays. A checkpoint without the
record (mmengine's own hook, or written before it) is compared on the settings its
recorded config (``meta.cfg``) holds, the dataset length excepted.
"""
import json
from typing import Any, Dict, List, Optional

from mmengine.config import Config
from mmengine.dist import get_world_size

__all__ = ['run_settings', 'settings_from_config', 'recorded_settings', 'resume_differences',
           'check_resume', 'ChangedResumeError', 'CONSEQUENCES']

#: setting -> what no longer replays when it changed
CONSEQUENCES = {
    'batch_size': 'the batches after the checkpoint are not those of an uninterrupted run '
                  '(a position now names other samples)',
    'world_size': 'the batches after the checkpoint are not those of an uninterrupted run '
                  '(each rank draws another part of the data)',
    'dataset_length': 'the batches after the checkpoint are not those of an uninterrupted '
                      'run (the sampler\'s order is over another dataset)',
    'seed': 'the sampler\'s order and the augmentation draws differ from the '
            'uninterrupted run\'s',
    'sampler': 'the sampler\'s order differs from the uninterrupted run\'s',
    'param_scheduler': 'the checkpoint\'s scheduler state is restored: the learning rate '
                       'continues the old schedule, not the new one',
    'optim_wrapper': 'the checkpoint\'s optimizer state is restored: its learning rate and '
                     'settings are the old ones where the state holds them',
    'model': 'the weights were trained by another model setting',
    'train_pipeline': 'the samples before the checkpoint were made by another training '
                      'pipeline',
}


class ChangedResumeError(RuntimeError):
    """``--resume`` of a checkpoint whose run settings differ from this run's."""


def _jsonable(obj: Any) -> Any:
    """A plain, comparable copy (tuples as lists, anything else by its repr)."""
    return json.loads(json.dumps(obj, default=repr, sort_keys=True))


def settings_from_config(cfg: Config) -> Dict[str, Any]:
    """The settings of :data:`CONSEQUENCES` that a config holds (all but the world size
    and the dataset length)."""
    loader = cfg.get('train_dataloader') or {}
    dataset = loader.get('dataset') or {}
    out = dict(batch_size=loader.get('batch_size'),
               seed=(cfg.get('randomness') or {}).get('seed'),
               sampler=loader.get('sampler'),
               param_scheduler=cfg.get('param_scheduler'),
               optim_wrapper=cfg.get('optim_wrapper'),
               model=cfg.get('model'),
               train_pipeline=dataset.get('pipeline'))
    return _jsonable(out)


def run_settings(runner) -> Dict[str, Any]:
    """The settings of the running training (:data:`CONSEQUENCES`): the config's, with
    the batch size, the number of ranks and the dataset length of the built loader."""
    out = settings_from_config(runner.cfg)
    loader = runner.train_loop.dataloader
    batch = loader.batch_size if loader.batch_size is not None else \
        getattr(loader.batch_sampler, 'batch_size', None)
    out.update(batch_size=batch, world_size=get_world_size(),
               dataset_length=len(loader.dataset))
    return out


def _leaf_diffs(old: Any, new: Any, path: str, out: List[str], limit: int = 4) -> None:
    if len(out) >= limit:
        return
    if isinstance(old, dict) and isinstance(new, dict):
        for k in sorted(set(old) | set(new)):
            if old.get(k) != new.get(k):
                _leaf_diffs(old.get(k), new.get(k), f'{path}.{k}', out, limit)
        return
    if (isinstance(old, list) and isinstance(new, list) and len(old) == len(new)):
        for i, (a, b) in enumerate(zip(old, new)):
            if a != b:
                _leaf_diffs(a, b, f'{path}.{i}', out, limit)
        return
    out.append(f'{path}: {old!r} -> {new!r}')


def resume_differences(recorded: Dict[str, Any], current: Dict[str, Any]) -> List[str]:
    """One line per setting that differs: its name, the changed paths (a few) with the
    checkpoint's and the run's values, and what no longer replays. Settings that the
    record lacks are not compared."""
    lines = []
    for key, consequence in CONSEQUENCES.items():
        if key not in recorded or key not in current:
            continue
        old, new = _jsonable(recorded[key]), _jsonable(current[key])
        if old == new:
            continue
        paths: List[str] = []
        _leaf_diffs(old, new, key, paths)
        lines.append(f'{"; ".join(paths)} ({consequence})')
    return lines


def recorded_settings(checkpoint: dict) -> Optional[Dict[str, Any]]:
    """The settings a checkpoint records: its ``meta.run_settings``, else those of the
    config text mmengine stores (``meta.cfg``); None when neither can be read."""
    meta = checkpoint.get('meta') or {}
    if isinstance(meta.get('run_settings'), dict):
        return meta['run_settings']
    text = meta.get('cfg')
    if not isinstance(text, str):
        return None
    try:
        return settings_from_config(Config.fromstring(text, file_format='.py'))
    except Exception:                       # noqa: BLE001 - an unreadable text: no record
        return None


def check_resume(runner, checkpoint: dict, path: Optional[str] = None) -> List[str]:
    """Compare the checkpoint being resumed with the run (see the module docstring).

    Returns:
        list: The differences (logged as warnings when ``allow_changed_resume``).

    Raises:
        ChangedResumeError: naming the checkpoint and each difference, unless the config
            sets ``allow_changed_resume=True``.
    """
    recorded = recorded_settings(checkpoint)
    where = path or 'the checkpoint'
    if recorded is None:
        runner.logger.warning(f'{where} records no run settings: not compared with this '
                              'run (an exact resume needs the same batch size, data, '
                              'schedule and model)')
        return []
    diffs = resume_differences(recorded, run_settings(runner))
    if not diffs:
        return []
    listed = '\n  '.join(diffs)
    if not runner.cfg.get('allow_changed_resume', False):
        raise ChangedResumeError(
            f'--resume {where}: the run\'s settings differ from the checkpoint\'s, so the '
            f'resumed run would not replay the interrupted one:\n  {listed}\nResume with '
            'the checkpoint\'s settings, start a new run (another --work-dir, load_from= '
            'the checkpoint for its weights), or resume anyway with --cfg-options '
            'allow_changed_resume=True')
    runner.logger.warning(f'Resuming {where} with changed settings '
                          f'(allow_changed_resume=True); what no longer replays:\n  {listed}')
    return diffs
