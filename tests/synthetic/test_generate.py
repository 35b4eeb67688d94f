"""Determinism, bad arguments, and interrupted generation leave no partial dataset."""
import hashlib
import os
import os.path as osp
import pickle

import pytest
from conftest import run_python

import asyncdepth_plugin.synthetic.generate as gen
from asyncdepth_plugin.synthetic import generate_dataset, get_preset

MICRO = get_preset('tiny', route_length=40.0, traversals=2)


def tree_hashes(root):
    out = {}
    for d, _, files in os.walk(root):
        for f in files:
            p = osp.join(d, f)
            out[osp.relpath(p, root)] = hashlib.sha256(open(p, 'rb').read()).hexdigest()
    return out


@pytest.mark.parametrize('fmt', ['lyft', 'ithaca365'])
def test_same_seed_same_bytes_other_seed_other_town(tmp_path, fmt):
    a = tree_hashes(generate_dataset(str(tmp_path / 'a'), MICRO, fmt, seed=3,
                                     progress=False)['root'])
    b = tree_hashes(generate_dataset(str(tmp_path / 'b'), MICRO, fmt, seed=3,
                                     progress=False)['root'])
    c = tree_hashes(generate_dataset(str(tmp_path / 'c'), MICRO, fmt, seed=4,
                                     progress=False)['root'])
    assert a == b and len(a) > 20
    table = 'v1.01-train/ego_pose.json' if fmt == 'lyft' else 'v1.1/ego_pose.json'
    assert a[table] != c[table]
    assert sum(a.get(k) != v for k, v in c.items()) > 0.9 * len(c)


def test_two_workers_write_the_same_bytes(tmp_path):
    a = generate_dataset(str(tmp_path / 'a'), MICRO, 'lyft', seed=5, progress=False)
    b = generate_dataset(str(tmp_path / 'b'), MICRO, 'lyft', seed=5, workers=2, progress=False)
    assert tree_hashes(a['root']) == tree_hashes(b['root'])


def test_existing_output_is_refused_untouched(tmp_path):
    out = tmp_path / 'out'
    out.mkdir()
    (out / 'keep.txt').write_text('mine')
    with pytest.raises(FileExistsError, match='--overwrite'):
        generate_dataset(str(out), MICRO, 'lyft', progress=False)
    assert os.listdir(out) == ['keep.txt'] and not osp.exists(str(out) + '.partial')
    generate_dataset(str(out), MICRO, 'lyft', progress=False, overwrite=True)
    assert not (out / 'keep.txt').exists() and (out / 'v1.01-train').is_dir()


def test_cli_errors_are_clear_and_leave_nothing(tmp_path):
    proc = run_python(['tools/make_synthetic.py', '--preset', 'huge', '--out',
                       str(tmp_path / 'x')], timeout=60, check=False)
    assert proc.returncode == 2 and 'huge' in proc.stderr and not (tmp_path / 'x').exists()
    blocker = tmp_path / 'a_file'
    blocker.write_text('')
    proc = run_python(['tools/make_synthetic.py', '--out', str(blocker / 'sub' / 'out')],
                      timeout=120, check=False)
    assert proc.returncode == 2 and 'a_file' in proc.stderr
    (tmp_path / 'full').mkdir()
    (tmp_path / 'full' / 'f').write_text('')
    proc = run_python(['tools/make_synthetic.py', '--out', str(tmp_path / 'full')],
                      timeout=120, check=False)
    assert proc.returncode == 2 and 'not empty' in proc.stderr
    assert sorted(os.listdir(tmp_path)) == ['a_file', 'full']


def test_interrupted_generation_resumes_to_the_same_dataset(tmp_path, monkeypatch):
    ref = tree_hashes(generate_dataset(str(tmp_path / 'ref'), MICRO, 'lyft', seed=1,
                                       progress=False)['root'])
    real, calls = gen._run_drive, []

    def dies_on_the_third(job):
        calls.append(job[0])
        if len(calls) == 3:
            raise KeyboardInterrupt('killed')
        return real(job)
    monkeypatch.setattr(gen, '_run_drive', dies_on_the_third)
    out = str(tmp_path / 'out')
    with pytest.raises(KeyboardInterrupt):
        generate_dataset(out, MICRO, 'lyft', seed=1, progress=False)
    assert not osp.exists(out)                       # nothing half-written at OUT
    assert len(os.listdir(osp.join(out + '.partial', '.shards'))) == 2
    monkeypatch.setattr(gen, '_run_drive', real)
    calls.clear()
    summary = generate_dataset(out, MICRO, 'lyft', seed=1, progress=False)
    assert summary['scenes'] == 4 and not osp.exists(out + '.partial')
    assert tree_hashes(summary['root']) == ref


def test_drives_sets_how_many_past_traversals_a_training_sample_has(tmp_path):
    """--drives replaces the preset's drive count; the Ithaca365 layout holds out the latest
    quarter of the drives, so with 8 a training sample has 5 past drives (the 5 slots of
    num_traversals all filled) and a test sample up to 7."""
    from asyncdepth_plugin.datasets.converters import create_ithaca365
    proc = run_python(['tools/make_synthetic.py', '--preset', 'tiny', '--format', 'ithaca365',
                       '--drives', '1', '--out', str(tmp_path / 'bad')], timeout=60,
                      check=False)
    assert proc.returncode == 2 and '--drives' in proc.stderr
    assert not (tmp_path / 'bad').exists()
    out = str(tmp_path / 'world')
    run_python(['tools/make_synthetic.py', '--preset', 'tiny', '--format', 'ithaca365',
                '--drives', '8', '--no-progress', '--out', out], timeout=600)
    create_ithaca365(out, str(tmp_path / 'prepared'), progress=False)
    counts = {}
    for split in ('train', 'test'):
        infos = pickle.load(open(tmp_path / 'prepared' / f'ithaca365_infos_{split}.pkl', 'rb'))
        counts[split] = [len(f['past_traversals']) for f in infos['data_list']]
        assert len({f['scene'] for f in infos['data_list']}) == (6 if split == 'train' else 2)
    assert max(counts['train']) == 5 and max(counts['test']) == 7


def test_a_negative_seed_names_the_flag(tmp_path):
    proc = run_python(['tools/make_synthetic.py', '--seed', '-1', '--out', str(tmp_path / 'w')],
                      timeout=120, check=False)
    assert proc.returncode == 2 and '--seed must be >= 0' in proc.stderr
    assert not (tmp_path / 'w').exists()
