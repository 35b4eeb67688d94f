"""build_store: a build killed half-way and rerun writes the same files as a clean one."""
import hashlib
import os
import os.path as osp

import mmengine
import pytest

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
