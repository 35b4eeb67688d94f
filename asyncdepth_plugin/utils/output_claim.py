"""One writer per output folder: a claim held from the first check to the publish.

``claim_output(OUT)`` takes an exclusive ``flock`` on ``OUT.lock`` (next to ``OUT``) and
records the writer in it (pid, host, command, start time). A second writer of the same
``OUT`` stops at once with :class:`OutputBusyError` naming the first. The kernel drops the
lock when its process ends, however it ends, so the file a killed writer leaves is not a
lock any more: the next claim takes it over and logs whose it was (a stale lock).

While a claim is held, SIGTERM (a scheduler's stop, ``kill``) is turned into
``SystemExit(143)`` after the temporaries of interrupted writes (``.NAME.XXXX.tmp``) in
the claimed folders are deleted, so the writes in flight clean up after themselves
(:func:`~.atomic_io.atomic_write`) instead of the process dying between two bytes. The
same temporaries left by a writer that was killed outright (``kill -9``) are deleted when
the next claim starts (:func:`~.atomic_io.remove_temporaries`).

Used by ``tools/create_data.py`` and the SynthTown generator (through
:func:`~.output_dir.check_out_dir`) and ``tools/build_map.py``.
"""
import fcntl
import json
import os
import os.path as osp
import signal
import socket
import sys
import threading
import time
from typing import Dict, List, Optional, Sequence

from mmengine.logging import print_log

from .atomic_io import remove_temporaries

__all__ = ['OutputBusyError', 'claim_output', 'release_output', 'held_claims']


class OutputBusyError(FileExistsError):
    """Another live process is writing the output folder."""


class _Claim:
    def __init__(self, fd: int, lock: str, folders: List[str]) -> None:
        self.fd, self.lock, self.folders = fd, lock, folders


_HELD: Dict[str, _Claim] = {}
_PREVIOUS_HANDLER = None


def _read_record(fd: int) -> dict:
    try:
        os.lseek(fd, 0, os.SEEK_SET)
        data = os.read(fd, 65536)
        return json.loads(data.decode() or '{}')
    except (OSError, ValueError):
        return {}


def _describe(record: dict) -> str:
    if not record:
        return 'a writer that left no record'
    when = time.strftime('%Y-%m-%d %H:%M:%S', time.localtime(record.get('started', 0)))
    return (f'pid {record.get("pid")} on {record.get("host")}, started {when}: '
            f'{record.get("command")}')


def _on_sigterm(signum, frame):
    for claim in list(_HELD.values()):
        for folder in claim.folders:
            if osp.isdir(folder):
                remove_temporaries(folder)
    raise SystemExit(128 + signum)


def _install_sigterm() -> None:
    global _PREVIOUS_HANDLER
    if threading.current_thread() is not threading.main_thread():
        return
    current = signal.getsignal(signal.SIGTERM)
    if current is _on_sigterm or current not in (signal.SIG_DFL, None):
        return                               # someone else's handler stays
    _PREVIOUS_HANDLER = current
    signal.signal(signal.SIGTERM, _on_sigterm)


def _restore_sigterm() -> None:
    global _PREVIOUS_HANDLER
    if (_PREVIOUS_HANDLER is not None and threading.current_thread() is
            threading.main_thread() and signal.getsignal(signal.SIGTERM) is _on_sigterm):
        signal.signal(signal.SIGTERM, _PREVIOUS_HANDLER)
    _PREVIOUS_HANDLER = None


def claim_output(out_dir: str, folders: Optional[Sequence[str]] = None) -> str:
    """Claim ``out_dir`` for this process (again: a no-op); returns the lock file.

    Args:
        out_dir (str): The output folder (it need not exist); the lock is ``out_dir +
            '.lock'``.
        folders (Sequence[str], optional): The folders whose temporaries are deleted on
            SIGTERM; default ``out_dir`` and ``out_dir + '.partial'``.

    Raises:
        OutputBusyError: naming the live writer that holds it.
    """
    out_dir = osp.abspath(out_dir)
    if out_dir in _HELD:
        return _HELD[out_dir].lock
    lock = out_dir + '.lock'
    os.makedirs(osp.dirname(lock), exist_ok=True)
    while True:
        fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = _read_record(fd)
            os.close(fd)
            raise OutputBusyError(f'output {out_dir!r} is being written by another process '
                                  f'({_describe(holder)}; lock {lock}): wait until it ends, '
                                  'or give another output folder')
        try:                                 # a releasing writer may have unlinked it
            same = os.stat(lock).st_ino == os.fstat(fd).st_ino
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)
    stale = _read_record(fd)
    if stale:
        print_log(f'{lock}: a lock left by a writer that is no longer running '
                  f'({_describe(stale)}) is taken over', logger='current', level=30)
    record = dict(pid=os.getpid(), host=socket.gethostname(), started=time.time(),
                  command=' '.join(sys.argv) or sys.executable)
    os.ftruncate(fd, 0)
    os.lseek(fd, 0, os.SEEK_SET)
    os.write(fd, json.dumps(record).encode())
    os.fsync(fd)
    _HELD[out_dir] = _Claim(fd, lock, list(folders) if folders is not None
                            else [out_dir, out_dir + '.partial'])
    _install_sigterm()
    return lock


def release_output(out_dir: str) -> None:
    """Give up the claim on ``out_dir`` (if held): the lock file is removed."""
    claim = _HELD.pop(osp.abspath(out_dir), None)
    if claim is None:
        return
    try:
        os.remove(claim.lock)
    except FileNotFoundError:
        pass
    os.close(claim.fd)
    if not _HELD:
        _restore_sigterm()


def held_claims() -> List[str]:
    """The output folders this process holds."""
    return sorted(_HELD)
