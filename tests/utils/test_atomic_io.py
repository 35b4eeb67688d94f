"""Write-then-rename: no partial file on failure, normal permissions on success."""
import os
import stat

import pytest

from asyncdepth_plugin.utils import atomic_write, dump_atomic


def test_failed_write_leaves_nothing_and_keeps_the_old_file(tmp_path):
    path = tmp_path / 'out.bin'
    path.write_bytes(b'old')

    def fails(f):
        f.write(b'half')
        raise RuntimeError('disk full')
    with pytest.raises(RuntimeError):
        atomic_write(str(path), fails)
    assert path.read_bytes() == b'old'
    assert os.listdir(tmp_path) == ['out.bin']


def test_written_file_has_umask_permissions(tmp_path):
    old = os.umask(0o022)
    try:
        dump_atomic({'a': 1}, str(tmp_path / 'sub' / 'x.json'))
    finally:
        os.umask(old)
    mode = stat.S_IMODE(os.stat(tmp_path / 'sub' / 'x.json').st_mode)
    assert mode == 0o644
    assert (tmp_path / 'sub' / 'x.json').read_text().replace(' ', '') == '{"a":1}'
