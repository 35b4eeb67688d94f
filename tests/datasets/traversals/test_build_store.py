"""build_store: a build killed half-way and rerun writes the same files as a clean one."""
import hashlib
import os
import os.path as osp
import subprocess

import mmengine
import numpy as np
import pytest
from conftest import REPO

from asyncdepth_plugin.datasets.converters import sensor_poses
from asyncdepth_plugin.datasets.traversals import build_store as build_store_mod
from asyncdepth_plugin.datasets.traversals.build_store import build_store
from asyncdepth_plugin.datasets.traversals.store import frame_path


def infos(out, name, split):
    return mmengine.load(osp.join(out, f'{name}_infos_{split}.pkl'))


def test_store_build_killed_and_rerun_gives_the_same_files(prepared_lyft, tmp_path,
                                                           monkeypatch, lyft_db):
    raw_root, out, _ = prepared_lyft
    f = infos(out, 'lyft', 'train')['data_list']
    toks = sorted({tok for x in f[:10] for t in x['past_traversals'] for tok in t['frames']})
    jobs = []
    for tok in toks:
        s2e, e2g, sd, _ = sensor_poses(lyft_db, tok)
        jobs.append((tok, osp.join(raw_root, 'v1.01-train', sd['filename']), e2g @ s2e))
    clean = str(tmp_path / 'clean')
    build_store(jobs, clean, 5, progress=False)
    real, count = build_store_mod._encode_one, [0]

    def dies(job):
        count[0] += 1
        if count[0] == 4:
            raise KeyboardInterrupt
        return real(job)
    monkeypatch.setattr(build_store_mod, '_encode_one', dies)
    killed = str(tmp_path / 'killed')
    with pytest.raises(KeyboardInterrupt):
        build_store(jobs, killed, 5, progress=False)
    # a half-written file from the kill: the rerun must not trust it
    os.makedirs(osp.dirname(frame_path(killed, toks[-1])), exist_ok=True)
    with open(frame_path(killed, toks[-1]), 'wb') as fh:
        fh.write(b'ADTS\x01garbage')
    monkeypatch.setattr(build_store_mod, '_encode_one', real)
    stats = build_store(jobs, killed, 5, progress=False)
    assert stats['skipped'] == 3 and stats['written'] == len(jobs) - 3

    def digest(root):
        return {t: hashlib.sha256(open(frame_path(root, t), 'rb').read()).hexdigest()
                for t in toks}
    assert digest(clean) == digest(killed)


def test_pool_workers_stop_when_the_build_is_killed(tmp_path):
    """kill -9 of the main process of a 2-worker store build: its workers end with it and
    write nothing more."""
    import signal
    import sys
    import time
    # frames large enough that a worker's chunk of 8 takes about a second, as on Lyft
    raw = str(tmp_path / 'big.bin')
    rng = np.random.default_rng(0)
    rng.uniform(-60, 60, size=(300000, 5)).astype(np.float32).tofile(raw)
    store = tmp_path / 'store'
    script = tmp_path / 'build.py'
    script.write_text(
        'import numpy as np\n'
        'from asyncdepth_plugin.datasets.traversals.build_store import build_store\n'
        f'jobs = [("%032x" % i, {raw!r}, np.eye(4)) for i in range(100000)]\n'
        f'build_store(jobs, {str(store)!r}, 5, workers=2, progress=False)\n')
    proc = subprocess.Popen([sys.executable, str(script)], cwd=str(tmp_path),
                            env=dict(os.environ, PYTHONPATH=REPO))

    def count():
        return sum(len(f) for _, _, f in os.walk(store))

    def children(pid):
        out = []
        for entry in os.listdir('/proc'):
            if entry.isdigit():
                try:
                    stat = open(f'/proc/{entry}/stat').read()
                except OSError:
                    continue
                if int(stat.rsplit(')', 1)[1].split()[1]) == pid:
                    out.append(int(entry))
        return out

    def alive(pid):
        try:
            return open(f'/proc/{pid}/stat').read().rsplit(')', 1)[1].split()[0] != 'Z'
        except OSError:
            return False

    try:
        deadline = time.time() + 120
        while count() < 4 and time.time() < deadline and proc.poll() is None:
            time.sleep(0.02)
        assert count() >= 4, 'the build did not start'
        workers = children(proc.pid)
        assert len(workers) >= 2, workers
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        at_kill = count()
        deadline = time.time() + 10
        while [w for w in workers if alive(w)] and time.time() < deadline:
            time.sleep(0.05)
        assert not [w for w in workers if alive(w)], 'pool workers outlived their parent'
        # left alone, each worker would finish its chunk of 8 frames (about a second here)
        time.sleep(0.5)
        assert count() - at_kill <= 2, (at_kill, count())     # at most the writes in flight
    finally:
        if proc.poll() is None:
            proc.kill()
        for w in children(proc.pid) + (workers if 'workers' in locals() else []):
            if alive(w):
                os.kill(w, signal.SIGKILL)
