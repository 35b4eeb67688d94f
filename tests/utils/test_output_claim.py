"""One writer per output folder: a second writer stops at once naming the first, the lock
of a dead writer is taken over, and SIGTERM deletes the temporaries of the writes in
flight (create_data, make_synthetic, build_map)."""
import glob
import importlib.util
import os
import os.path as osp
import signal
import subprocess
import sys
import textwrap

from conftest import REPO

# a writer that claims OUT, starts a write in OUT.partial and waits (to be stopped)
HOLDER = textwrap.dedent('''
    import os, sys, time
    from asyncdepth_plugin.utils.output_claim import claim_output
    out = sys.argv[1]
    claim_output(out)
    os.makedirs(out + '.partial/traversal_store', exist_ok=True)
    open(out + '.partial/traversal_store/.abc.bin.x1y2.tmp', 'wb').write(b'half')
    print('held', flush=True)
    time.sleep(120)
''')


def _hold(out):
    proc = subprocess.Popen([sys.executable, '-c', HOLDER, out], cwd=REPO,
                            env=dict(os.environ, PYTHONPATH=REPO), stdout=subprocess.PIPE,
                            text=True)
    assert proc.stdout.readline().strip() == 'held'
    return proc


def _tool(name):
    spec = importlib.util.spec_from_file_location(f'tool_{name}',
                                                  osp.join(REPO, 'tools', f'{name}.py'))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_a_second_create_data_stops_at_once_naming_the_first(tmp_path, capsys):
    from asyncdepth_plugin.utils.output_claim import release_output
    from asyncdepth_plugin.utils.output_dir import check_out_dir
    out = str(tmp_path / 'out')
    holder = _hold(out)
    try:
        raw = tmp_path / 'raw' / 'v1.01-train' / 'v1.01-train'
        raw.mkdir(parents=True)                     # never read: the claim comes first
        code = _tool('create_data').main(['lyft', '--root', str(tmp_path / 'raw'),
                                          '--out', out, '--no-progress'])
        err = capsys.readouterr().err
        assert code == 2
        assert f'is being written by another process (pid {holder.pid} on ' in err, err
        assert f'lock {out}.lock' in err
        # the first writer's build folder is untouched
        assert glob.glob(out + '.partial/traversal_store/.*.tmp')
    finally:
        holder.kill()
        holder.wait()
    # killed outright: its lock is stale, the next writer takes it over, and holds it
    assert check_out_dir(out) == out
    proc = subprocess.run([sys.executable, '-c', HOLDER, out], cwd=REPO, text=True,
                          env=dict(os.environ, PYTHONPATH=REPO), capture_output=True,
                          timeout=120)
    assert proc.returncode != 0 and 'OutputBusyError' in proc.stderr
    assert f'(pid {os.getpid()} on ' in proc.stderr
    release_output(out)
    assert not osp.exists(out + '.lock')


def test_sigterm_deletes_the_temporaries_of_the_writes_in_flight(tmp_path):
    out = str(tmp_path / 'out')
    holder = _hold(out)
    holder.send_signal(signal.SIGTERM)
    assert holder.wait(timeout=60) == 128 + signal.SIGTERM
    assert osp.isdir(out + '.partial/traversal_store')
    assert not glob.glob(out + '.partial/**/.*.tmp', recursive=True)
