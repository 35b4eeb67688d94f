"""Checkpoints that survive a kill, and resuming from the last complete one.

mmengine's ``CheckpointHook`` first deletes the oldest checkpoint (``max_keep_ckpts``),
then writes the new one under its final name and then ``last_checkpoint``: a kill while
the file is written leaves a partial ``iter_N.pth``, possibly no complete checkpoint at
all, and a ``last_checkpoint`` naming a deleted file. :class:`AtomicCheckpointHook`
orders it so that a kill at any moment leaves a complete checkpoint that
``last_checkpoint`` names:

1. the checkpoint is written to a dot-file in the same folder (``.iter_N.pth.<pid>.tmp``),
   flushed to disk and renamed to ``iter_N.pth``;
2. ``last_checkpoint`` is replaced (written then renamed) to name it;
3. only then the checkpoints beyond ``max_keep_ckpts`` are deleted.

Temporaries left by a killed run are deleted when training starts again. During training
SIGTERM (a scheduler's stop, ``kill``) ends the run with ``SystemExit(143)`` instead of
killing it between two bytes, so a checkpoint being written is removed and the previous
ones and ``last_checkpoint`` stay as they were.

Each checkpoint also records the run's settings (batch size, ranks, dataset length, seed,
schedule, optimizer, model, training pipeline; ``meta.run_settings``), and ``--resume``
refuses a checkpoint whose settings differ from the run's, naming each, unless
``allow_changed_resume=True`` (:mod:`.resume_check`).

:func:`find_resumable_checkpoint` is what ``tools/train.py --resume`` resumes from: the
newest complete checkpoint; incomplete or corrupt files (a kill under mmengine's own hook,
a full disk, a bit flip) are skipped with a warning that names them and says why.
"""
import glob
import logging
import os
import os.path as osp
import re
import signal
import threading
import zipfile
from typing import Callable, List, Optional, Tuple

from mmdet3d.registry import HOOKS
from mmengine.dist import is_main_process
from mmengine.fileio.backends import LocalBackend
from mmengine.hooks import CheckpointHook
from mmengine.logging import print_log
from mmengine.runner import BaseLoop, Runner

from ..utils import atomic_write
from .resume_check import check_resume, run_settings

__all__ = ['AtomicCheckpointHook', 'checkpoint_problem', 'find_resumable_checkpoint']

_STEP = re.compile(r'^(iter|epoch)_(\d+)\.pth$')


def _sigterm_to_exit(signum, frame):
    raise SystemExit(128 + signum)


def _fsync_file(path: str) -> None:
    with open(path, 'rb') as f:
        os.fsync(f.fileno())


def _fsync_dir(path: str) -> None:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


@HOOKS.register_module()
class AtomicCheckpointHook(CheckpointHook):
    """mmengine's ``CheckpointHook`` (same arguments) whose checkpoints are written to a
    temporary file and renamed, ``last_checkpoint`` updated after the file is complete and
    old checkpoints deleted after that. For a non-local ``out_dir`` (a storage backend
    without renames) it behaves as mmengine's hook."""

    def before_train(self, runner: Runner) -> None:
        self._previous_sigterm = None
        if (threading.current_thread() is threading.main_thread()
                and signal.getsignal(signal.SIGTERM) in (signal.SIG_DFL, None)):
            # SIGTERM unwinds the run: a checkpoint being written is removed, not left
            self._previous_sigterm = signal.signal(signal.SIGTERM, _sigterm_to_exit)
        super().before_train(runner)
        if is_main_process() and isinstance(self.file_backend, LocalBackend):
            for path in glob.glob(osp.join(glob.escape(str(self.out_dir)), '.*.pth.*.tmp')):
                os.remove(path)
                runner.logger.warning(f'Removed {path}: a checkpoint whose write was '
                                      'interrupted (a killed run)')

    def after_run(self, runner: Runner) -> None:
        previous = getattr(self, '_previous_sigterm', None)
        if previous is not None and signal.getsignal(signal.SIGTERM) is _sigterm_to_exit:
            signal.signal(signal.SIGTERM, previous)
        self._previous_sigterm = None

    def before_save_checkpoint(self, runner: Runner, checkpoint: dict) -> None:
        """Record the run's settings in the checkpoint (compared on ``--resume``)."""
        if isinstance(getattr(runner, '_train_loop', None), BaseLoop):
            checkpoint.setdefault('meta', {})['run_settings'] = run_settings(runner)

    def after_load_checkpoint(self, runner: Runner, checkpoint: dict) -> None:
        """On ``--resume``: refuse a checkpoint of other run settings (or log what no
        longer replays with ``allow_changed_resume``), before anything is restored."""
        if runner.cfg.get('resume', False) and \
                isinstance(getattr(runner, '_train_loop', None), BaseLoop):
            check_resume(runner, checkpoint, runner.cfg.get('load_from'))

    def _save_checkpoint_with_step(self, runner: Runner, step: int, meta: dict) -> None:
        if not isinstance(self.file_backend, LocalBackend):
            return super()._save_checkpoint_with_step(runner, step, meta)
        keep_before = list(getattr(self, 'keep_ckpt_ids', []))
        drop = []
        if self.max_keep_ckpts > 0 and not (self.keep_ckpt_ids and
                                            self.keep_ckpt_ids[-1] == step):
            # recorded in the checkpoint (message hub) as mmengine does, deleted after it
            if len(self.keep_ckpt_ids) == self.max_keep_ckpts:
                drop.append(self.keep_ckpt_ids.popleft())
            self.keep_ckpt_ids.append(step)
            runner.message_hub.update_info('keep_ckpt_ids', list(self.keep_ckpt_ids))
        out_dir = str(self.out_dir)
        name = self.filename_tmpl.format(step)
        final = osp.join(out_dir, name)
        tmp_name = f'.{name}.{os.getpid()}.tmp'
        tmp = osp.join(out_dir, tmp_name)
        previous = self.last_ckpt
        self.last_ckpt = final
        runner.message_hub.update_info('last_ckpt', final)
        try:
            runner.save_checkpoint(out_dir, tmp_name, self.file_client_args,
                                   save_optimizer=self.save_optimizer,
                                   save_param_scheduler=self.save_param_scheduler,
                                   meta=meta, by_epoch=self.by_epoch,
                                   backend_args=self.backend_args, **self.args)
            if is_main_process():
                _fsync_file(tmp)
                os.replace(tmp, final)
                _fsync_dir(out_dir)
        except BaseException:
            if is_main_process() and osp.exists(tmp):
                os.remove(tmp)
            # nothing changed: the previous checkpoints and last_checkpoint stay as they were
            self.last_ckpt = previous
            if self.max_keep_ckpts > 0:
                self.keep_ckpt_ids.clear()
                self.keep_ckpt_ids.extend(keep_before)
                runner.message_hub.update_info('keep_ckpt_ids', keep_before)
            if previous is not None:
                runner.message_hub.update_info('last_ckpt', previous)
            raise
        if not is_main_process():
            return
        atomic_write(osp.join(runner.work_dir, 'last_checkpoint'),
                     lambda f: f.write(final.encode()))
        for old in drop:
            path = osp.join(out_dir, self.filename_tmpl.format(old))
            if osp.isfile(path):
                os.remove(path)


def checkpoint_problem(path: str) -> Optional[str]:
    """Why the checkpoint file ``path`` cannot be resumed from, or None if it is complete.

    A checkpoint of ``torch.save`` is a zip archive: a file cut short lacks its central
    directory, a flipped byte fails a member's CRC-32. Every byte is read, nothing is
    unpickled. A file of torch's legacy format (not a zip) is loaded to check it.
    """
    if not osp.isfile(path):
        return 'not found'
    if osp.getsize(path) == 0:
        return 'empty (0 bytes)'
    if not zipfile.is_zipfile(path):
        with open(path, 'rb') as f:
            if f.read(4) == b'PK\x03\x04':
                return ('incomplete: cut short (the zip archive torch.save writes has no '
                        'central directory)')
        from ..compat import load_trusted_local_checkpoint
        try:
            load_trusted_local_checkpoint(path, map_location='cpu')
        except Exception as e:           # noqa: BLE001 - any failure means unusable
            return f'incomplete or not a checkpoint ({type(e).__name__}: {e})'
        return None
    try:
        with zipfile.ZipFile(path) as z:
            bad = z.testzip()
    except (zipfile.BadZipFile, OSError, EOFError, ValueError) as e:
        return f'incomplete or corrupt ({type(e).__name__}: {e})'
    if bad is not None:
        return f'corrupt: {bad} fails its checksum'
    return None


def _step(path: str) -> Optional[Tuple[str, int]]:
    m = _STEP.match(osp.basename(path))
    return (m[1], int(m[2])) if m else None


def _candidates(folders: List[str], kind: Optional[str]) -> List[str]:
    """``iter_N.pth`` / ``epoch_N.pth`` in ``folders`` (of ``kind`` if given), newest
    first."""
    found = {}
    for folder in folders:
        for path in glob.glob(osp.join(glob.escape(folder), '*.pth')):
            s = _step(path)
            if s is not None and (kind is None or s[0] == kind):
                found[osp.abspath(path)] = s[1]
    return sorted(found, key=lambda p: (-found[p], p))


def _log_warning(msg: str) -> None:
    print_log(msg, logger='current', level=logging.WARNING)


def find_resumable_checkpoint(work_dir: str, explicit: Optional[str] = None,
                              warn: Optional[Callable[[str], None]] = None) -> Optional[str]:
    """The checkpoint that ``--resume`` resumes from, skipping incomplete ones.

    Args:
        work_dir (str): The run's work directory (``last_checkpoint`` is read there).
        explicit (str, optional): The file given to ``--resume``. If it is incomplete or
            corrupt, the newest complete checkpoint before it in its folder is taken.
        warn (callable, optional): Receives each warning (what is skipped and why);
            default: logged by mmengine's current logger.

    Returns:
        str | None: A complete checkpoint; None when there is none to resume from
        (training starts from iteration 0, as with mmengine, after a warning naming
        what was skipped).

    Raises:
        FileNotFoundError: ``explicit`` does not exist.
        RuntimeError: ``explicit`` is unusable and no complete checkpoint precedes it.
    """
    skipped = []
    _warn = warn or _log_warning

    def usable(path: str) -> bool:
        why = checkpoint_problem(path)
        if why is not None:
            skipped.append(f'{path}: {why}')
            _warn(f'Not resuming from checkpoint {path}: {why}; looking for an older one')
        return why is None

    if explicit is not None:
        if not osp.isfile(explicit):
            raise FileNotFoundError(f'--resume checkpoint {explicit!r} not found')
        if usable(explicit):
            return explicit
        s = _step(explicit)
        older = [p for p in _candidates([osp.dirname(osp.abspath(explicit))],
                                        s[0] if s else None)
                 if s is not None and _step(p)[1] < s[1]]
        for path in older:
            if usable(path):
                _warn(f'Resuming from {path} instead of {explicit}')
                return path
        raise RuntimeError(f'--resume checkpoint {explicit} cannot be resumed from ('
                           f'{skipped[0].split(": ", 1)[1]}) and no complete checkpoint '
                           'precedes it in its folder; give another one with --resume '
                           'CKPT, or train from the start without --resume')
    named = None
    save_file = osp.join(work_dir, 'last_checkpoint')
    if osp.isfile(save_file):
        with open(save_file) as f:
            named = f.read().strip() or None
    folders = [work_dir] + ([osp.dirname(named)] if named else [])
    kind = _step(named)[0] if named and _step(named) else None
    order = _candidates(folders, kind)
    if named and osp.abspath(named) not in order:
        order.insert(0, osp.abspath(named))      # a name outside the pattern: try it first
    for path in order:
        if usable(path):
            if named and osp.abspath(path) != osp.abspath(named):
                _warn(f'Resuming from {path}; last_checkpoint names {named}')
            return path
    if named is not None and not skipped:
        skipped.append(f'{named}: not found')
    if skipped:
        _warn('No complete checkpoint to resume from in ' + work_dir + ' (skipped: ' +
              '; '.join(skipped) + '): training starts from iteration 0')
    return None
