"""Folders that are complete or absent: build in ``OUT.partial/``, rename to ``OUT`` last.

Used by the SynthTown generator and ``tools/create_data.py``. The partial folder holds a
manifest of the command that builds it: a re-run of the same command resumes there, any
other command discards it first (nothing of another world or setting is reused). A reader
of ``OUT`` never sees a half-built output, and an ``OUT`` that is replaced
(``overwrite``) stays whole until the new one is complete.

One writer per output: :func:`check_out_dir` claims ``OUT`` (``OUT.lock``,
:mod:`.output_claim`), so a second command writing the same ``OUT`` stops at once naming
the first; the claim ends when the output is published (or the process ends). The
temporaries a killed writer left in ``OUT.partial`` are deleted when the build resumes
there, and on SIGTERM.
"""
import json
import os
import os.path as osp
import shutil

from .atomic_io import atomic_write, remove_temporaries
from .output_claim import claim_output, release_output

__all__ = ['check_out_dir', 'begin_partial', 'publish_partial', 'remove_temporaries']

MANIFEST = '.manifest.json'


def check_out_dir(out_dir: str, overwrite: bool = False) -> str:
    """Check ``out_dir`` before any work; returns its absolute path.

    Claims ``out_dir`` for this process (:func:`~.output_claim.claim_output`) once the
    checks pass; :func:`publish_partial` releases it.

    Raises:
        FileExistsError: if it is a file, a mount point (the final rename cannot replace
            it), or a non-empty folder without ``overwrite``;
            :class:`~.output_claim.OutputBusyError` when another live process writes it.
        PermissionError: if its parent cannot be created or written.
    """
    out_dir = osp.abspath(out_dir)
    parent = osp.dirname(out_dir)
    if osp.exists(out_dir) and not osp.isdir(out_dir):
        raise FileExistsError(f'output {out_dir!r} exists and is not a folder')
    if osp.ismount(out_dir):
        raise FileExistsError(f'output {out_dir!r} is a mount point: the output is built in '
                              f'{out_dir}.partial and renamed to it last, which cannot replace '
                              f'a mount point; give a folder inside it (e.g. {out_dir}/NAME)')
    if osp.isdir(out_dir) and os.listdir(out_dir) and not overwrite:
        raise FileExistsError(f'output folder {out_dir!r} exists and is not empty; pass '
                              '--overwrite to replace it (it is replaced only once the new '
                              'output is complete)')
    if not osp.isdir(parent):
        try:
            os.makedirs(parent, exist_ok=True)
        except OSError as e:
            raise PermissionError(f'cannot create the parent folder of {out_dir!r}: {e}')
    if not os.access(parent, os.W_OK):
        raise PermissionError(f'output location {parent!r} is not writable')
    claim_output(out_dir)
    return out_dir


def begin_partial(out_dir: str, manifest: dict) -> str:
    """The build folder ``out_dir + '.partial'``, resumed if it was started by the same
    ``manifest`` (a JSON-able dict of everything the output depends on), else empty."""
    work = out_dir + '.partial'
    manifest = json.loads(json.dumps(manifest))
    path = osp.join(work, MANIFEST)
    if osp.isdir(work):
        remove_temporaries(work)             # of writes a kill interrupted
        try:
            with open(path) as f:
                same = json.load(f) == manifest
        except (OSError, ValueError):
            same = False
        if not same:
            shutil.rmtree(work)
    os.makedirs(work, exist_ok=True)
    atomic_write(path, lambda f: f.write(json.dumps(manifest).encode()))
    return work


def publish_partial(work: str, out_dir: str) -> None:
    """Rename the finished ``work`` folder to ``out_dir`` (replacing an old one whole),
    after deleting the temporaries of interrupted writes and the manifest."""
    remove_temporaries(work)
    if osp.exists(osp.join(work, MANIFEST)):
        os.remove(osp.join(work, MANIFEST))
    try:
        if osp.isdir(out_dir):
            old = out_dir + '.old'
            if osp.exists(old):
                shutil.rmtree(old)
            os.rename(out_dir, old)
            os.rename(work, out_dir)
            shutil.rmtree(old)
        else:
            os.rename(work, out_dir)
    except OSError as e:
        raise OSError(e.errno, f'cannot rename the finished output {work} to {out_dir} '
                      f'({e.strerror}); the complete output is in {work}: move it where '
                      'you want it') from e
    finally:
        release_output(out_dir)
