"""The Ithaca365 converter's history defaults follow the authors' code on the real
dataset: frame offsets {0, 20, 40} m (their frames [0, 4, 8]; the paper's text says
{0, 10, 20}, SynthTown's default) and the devkit's five low-reflectance dates never used as
history. A SynthTown Ithaca365 tree, made to look real (no marker, a real log location),
with one training drive renamed to an excluded date."""
import json
import os
import pickle
import subprocess

from asyncdepth_plugin.datasets.converters import create_ithaca365
from asyncdepth_plugin.datasets.converters.ithaca365 import (
    ITHACA_OFFSETS,
    PAPER_ITHACA_OFFSETS,
    scene_date_key,
)
from asyncdepth_plugin.datasets.ithaca365_tables import IGNORED_HISTORY_DATES


def _rewrite(path, edit):
    rows = json.loads(path.read_text())
    edit(rows)
    os.remove(path)                                  # a hard link: never edit the original
    path.write_text(json.dumps(rows))


def _history_scenes(out, split):
    with open(f'{out}/ithaca365_infos_{split}.pkl', 'rb') as f:
        data = pickle.load(f)['data_list']
    return {t['scene'] for fr in data for t in fr['past_traversals']}


def test_real_defaults_are_the_authors_offsets_and_the_devkits_excluded_dates(
        synthtown_ithaca, tmp_path):
    assert ITHACA_OFFSETS == (0.0, 20.0, 40.0) and PAPER_ITHACA_OFFSETS == (0.0, 10.0, 20.0)
    assert len(set(IGNORED_HISTORY_DATES)) == 5 and '12-19-2021b' in IGNORED_HISTORY_DATES
    copy = tmp_path / 'ithaca'
    subprocess.run(['cp', '-al', synthtown_ithaca[0], str(copy)], check=True)
    os.remove(copy / 'synthtown.json')
    _rewrite(copy / 'v1.1' / 'log.json',
             lambda rows: [r.update(location='Ithaca, NY') for r in rows])
    names = sorted((s['name'] for s in json.loads((copy / 'v1.1' / 'scene.json').read_text())),
                   key=scene_date_key)
    test_dates, train_dates = names[-1:], names[:-1]
    renamed = IGNORED_HISTORY_DATES[1]
    old = train_dates[0]

    def rename(rows):
        for r in rows:
            if r['name'] == old:
                r['name'] = renamed
    _rewrite(copy / 'v1.1' / 'scene.json', rename)
    train_dates = [renamed] + train_dates[1:]
    runs = {}
    for tag, extra in (('default', {}), ('kept', dict(ignored_history_dates=()))):
        out = str(tmp_path / tag)
        runs[tag] = out, create_ithaca365(str(copy), out, test_dates=test_dates,
                                          train_dates=train_dates, progress=False, **extra)
    out, summary = runs['default']
    assert summary['source'] == 'real'
    assert tuple(summary['offsets']) == ITHACA_OFFSETS
    history = _history_scenes(out, 'train') | _history_scenes(out, 'test')
    assert history and renamed not in history             # never history ...
    with open(f'{out}/ithaca365_infos_train.pkl', 'rb') as f:
        own = {fr['scene'] for fr in pickle.load(f)['data_list']}
    assert renamed in own                                  # ... but its samples stay
    kept_out, _ = runs['kept']
    assert renamed in _history_scenes(kept_out, 'train')   # the exclusion is what removed it


def test_synthtown_keeps_the_papers_offsets(prepared_ithaca):
    _, _, summary = prepared_ithaca
    assert summary['source'] == 'synthtown'
    assert tuple(summary['offsets']) == PAPER_ITHACA_OFFSETS
