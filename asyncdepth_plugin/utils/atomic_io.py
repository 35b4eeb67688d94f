"""Writing files so that no reader ever sees half of one: write a temp file, then rename."""
import os
import os.path as osp
import re
import tempfile
from typing import IO, Any, Callable, List, Optional

import mmengine

__all__ = ['atomic_write', 'dump_atomic', 'remove_temporaries']

# the temporaries of atomic_write: '.' + the final name + a random part + '.tmp'
_TEMPORARY = re.compile(r'^\..+\.tmp$')


def atomic_write(path: str, write: Callable[[IO[bytes]], Any]) -> None:
    """Create ``path`` through ``write(fileobj)`` on a temp file in the same folder + rename.

    On any error (or interruption) the temp file is removed and ``path`` is untouched.

    The file gets the permissions a plain ``open(path, 'wb')`` would give (0666 minus the
    umask), not mkstemp's 0600.

    Args:
        path (str): Destination.
        write (Callable[[BinaryIO], None]): Writes the content into the binary file object.
    """
    d = osp.dirname(osp.abspath(path))
    os.makedirs(d, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=d, prefix='.' + osp.basename(path) + '.', suffix='.tmp')
    try:
        with os.fdopen(fd, 'wb') as f:
            write(f)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        if osp.exists(tmp):
            os.remove(tmp)
        raise


def dump_atomic(obj: Any, path: str, file_format: Optional[str] = None) -> None:
    """``mmengine.dump`` through :func:`atomic_write` (format from the suffix by default)."""
    fmt = file_format or osp.splitext(path)[1].lstrip('.')
    content = mmengine.dump(obj, file_format=fmt)
    if isinstance(content, str):
        content = content.encode()
    atomic_write(path, lambda f: f.write(content))


def remove_temporaries(folder: str) -> List[str]:
    """Delete the temporaries of :func:`atomic_write` (``.NAME.XXXX.tmp``) under
    ``folder``, left by writes a kill interrupted; returns their paths. Only for a folder
    no live process writes (a claimed one, :mod:`.output_claim`)."""
    removed = []
    for d, _, files in os.walk(folder):
        for name in files:
            if _TEMPORARY.match(name):
                try:
                    os.remove(osp.join(d, name))
                except FileNotFoundError:
                    continue
                removed.append(osp.join(d, name))
    return removed
