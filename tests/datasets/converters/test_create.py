"""create_lyft / create_ithaca365 (tools/create_data.py) on SynthTown tiny: splits, history,
the store, a complete-or-absent output, bad input named."""
import glob
import json
import os
import os.path as osp
import shutil
import subprocess

import mmengine
import numpy as np
import pytest
import torch
from conftest import lyft_tables_copy, run_python
from mmdet3d.registry import DATASETS
from mmengine.registry import init_default_scope

from asyncdepth_plugin.datasets import Ithaca365Tables, load_lidar_bin
from asyncdepth_plugin.datasets.converters import create_lyft, sensor_poses
from asyncdepth_plugin.datasets.lidar_io import TruncatedLidarFileWarning
from asyncdepth_plugin.datasets.traversals.store import read_frame


def infos(out, name, split):
    return mmengine.load(osp.join(out, f'{name}_infos_{split}.pkl'))


def test_lyft_resplit_is_geographic_and_history_stays_in_its_split(prepared_lyft, lyft_db):
    _, out, summary = prepared_lyft
    scenes = {}
    for split in ('train', 'test'):
        data = infos(out, 'lyft', split)
        assert data['metainfo']['cut_y'] == 1000.0 and len(data['data_list']) > 20
        assert summary['splits'][split]['kept'] == len(data['data_list'])
        ys = [np.asarray(f['ego2global'])[1, 3] for f in data['data_list']]
        assert (min(ys) >= 1000.0) if split == 'train' else (max(ys) < 1000.0)
        scenes[split] = {f['scene'] for f in data['data_list']}
    assert not scenes['train'] & scenes['test']
    for split in ('train', 'test'):
        own = {s['name'] for s in lyft_db.scene if s['name'].startswith(
            'north' if split == 'train' else 'south')}
        for f in infos(out, 'lyft', split)['data_list']:
            assert {t['scene'] for t in f['past_traversals']} <= own - {f['scene']}


def test_store_points_match_raw_frames_in_the_current_lidar_frame(prepared_lyft, lyft_db):
    raw_root, out, summary = prepared_lyft
    f = infos(out, 'lyft', 'train')['data_list'][5]
    cur_l2g = np.asarray(f['ego2global']) @ np.asarray(f['lidar_points']['lidar2ego'])
    store = osp.join(out, 'traversal_store')
    for tok in f['past_traversals'][0]['frames']:
        pts, l2g = read_frame(store, tok)
        s2e, e2g, sd, _ = sensor_poses(lyft_db, tok)
        np.testing.assert_allclose(l2g, e2g @ s2e, atol=1e-9)
        raw = load_lidar_bin(osp.join(raw_root, 'v1.01-train', sd['filename']), 5)
        past2cur = np.linalg.inv(cur_l2g) @ l2g
        a = pts.astype(np.float64) @ past2cur[:3, :3].T + past2cur[:3, 3]
        b = raw[:, :3].astype(np.float64) @ past2cur[:3, :3].T + past2cur[:3, 3]
        assert len(a) == len(b)
        assert np.abs(a - b).max() <= 0.005 * np.sqrt(3) + 1e-6   # half a 1 cm step per axis
    st = summary['storage']
    assert st['x_smaller_than_raw'] >= 7.0


def test_ithaca_dates_accuracy_and_history(prepared_ithaca, synthtown_ithaca):
    root, out, summary = prepared_ithaca
    tables = Ithaca365Tables(root)
    dates = sorted(s['name'] for s in tables.scene)
    train, test = infos(out, 'ithaca365', 'train'), infos(out, 'ithaca365', 'test')
    assert test['metainfo']['test_dates'] == dates[-1:]
    assert {f['scene'] for f in test['data_list']} == set(dates[-1:])
    assert all(f['accurate_localization'] for f in train['data_list'] + test['data_list'])
    assert sum(s['dropped'].get('inaccurate localisation', 0)
               for s in summary['splits'].values()) > 0
    for f in train['data_list']:
        assert {t['scene'] for t in f['past_traversals']} <= set(dates[:-1])
    # test samples may take history from train dates; ranked by hgt_stdev
    sd_by_tok = {sd['token']: sd for sd in tables.sample_data}
    for f in test['data_list'][:20]:
        stds = [tables.hgt_stdev(sd_by_tok[t['frames'][0]]) for t in f['past_traversals']]
        assert stds == sorted(stds)
        lidar_sd = sd_by_tok[f['lidar_points']['sample_data_token']]
        assert all(sd_by_tok[t['frames'][0]]['location_token'] == lidar_sd['location_token']
                   for t in f['past_traversals'])


def test_missing_file_and_empty_split_are_named(synthtown_lyft, prepared_lyft, tmp_path):
    copy = tmp_path / 'lyft'
    subprocess.run(['cp', '-al', synthtown_lyft[0], str(copy)], check=True)
    frame = infos(prepared_lyft[1], 'lyft', 'train')['data_list'][0]
    victim = frame['images']['CAM_BACK']['img_path']
    os.remove(copy / 'v1.01-train' / victim)
    with pytest.raises(FileNotFoundError, match=f"sample {frame['token']}.*{victim}"):
        create_lyft(str(copy), str(tmp_path / 'out'), progress=False)
    shutil.rmtree(tmp_path / 'out', ignore_errors=True)
    with pytest.raises(ValueError, match="'test' split is empty"):
        create_lyft(synthtown_lyft[0], str(tmp_path / 'out2'), cut_y=-1e9, progress=False)


def _store_files(out):
    return sorted(osp.relpath(p, out) for p in glob.glob(osp.join(out, 'traversal_store',
                                                                  '*', '*')))


def _interrupt_store_build(output_mod, root, out, monkeypatch):
    """create_lyft interrupted after the first five store jobs; returns the real
    ``build_store`` (for the rerun)."""
    real = output_mod.build_store

    def killed(jobs, store_dir, *args, **kwargs):
        real(jobs[:5], store_dir, *args, **kwargs)
        raise KeyboardInterrupt
    monkeypatch.setattr(output_mod, 'build_store', killed)
    with pytest.raises(KeyboardInterrupt):
        create_lyft(root, out, progress=False)
    return real


def test_output_is_complete_or_absent_and_a_rerun_resumes(synthtown_lyft, prepared_lyft,
                                                          tmp_path, monkeypatch):
    from asyncdepth_plugin.datasets.converters import output as output_mod
    root, clean = synthtown_lyft[0], prepared_lyft[1]
    out = str(tmp_path / 'out')
    real = _interrupt_store_build(output_mod, root, out, monkeypatch)
    # nothing at OUT: training cannot start on half a store, and says why
    assert not osp.exists(out) and osp.isdir(out + '.partial')
    with pytest.raises(FileNotFoundError, match=r'out\.partial exists.*interrupted'):
        DATASETS.build(dict(type='LyftResplitDataset', data_root=osp.join(root, 'v1.01-train'),
                            ann_file=osp.join(out, 'lyft_infos_train.pkl'), pipeline=[]))
    monkeypatch.setattr(output_mod, 'build_store', real)
    summary = create_lyft(root, out, progress=False)
    assert not osp.exists(out + '.partial')
    assert summary['store']['skipped'] == 5            # resumed, not rebuilt
    assert _store_files(out) == _store_files(clean)
    for rel in _store_files(out):
        assert open(osp.join(out, rel), 'rb').read() == open(osp.join(clean, rel), 'rb').read()
    assert sorted(os.listdir(out)) == sorted(os.listdir(clean))


def test_a_non_empty_out_is_refused_or_replaced_whole(synthtown_lyft, prepared_lyft, tmp_path):
    root, clean = synthtown_lyft[0], prepared_lyft[1]
    out = tmp_path / 'out'
    out.mkdir()
    (out / 'notes.txt').write_text('mine')
    with pytest.raises(FileExistsError, match='not empty.*--overwrite'):
        create_lyft(root, str(out), progress=False)
    assert (out / 'notes.txt').read_text() == 'mine'   # refused before any work
    # an older output with a store frame nobody references any more
    stale = out / 'traversal_store' / 'zz' / ('zz' + '0' * 30 + '.bin')
    stale.parent.mkdir(parents=True)
    stale.write_bytes(b'ADTS old')
    summary = create_lyft(root, str(out), progress=False, overwrite=True)
    assert not (out / 'notes.txt').exists() and not stale.exists()
    assert _store_files(str(out)) == _store_files(clean)
    assert summary['store']['total_bytes'] == sum(
        osp.getsize(osp.join(out, p)) for p in _store_files(str(out)))
    assert not osp.exists(str(out) + '.old')


def test_a_partial_folder_of_another_command_is_not_reused(synthtown_lyft, tmp_path):
    root, out = synthtown_lyft[0], str(tmp_path / 'out')
    from asyncdepth_plugin.utils.output_dir import begin_partial
    work = begin_partial(out, dict(dataset='lyft', other='settings'))
    stray = osp.join(work, 'traversal_store', 'ab', 'ab' + '1' * 30 + '.bin')
    os.makedirs(osp.dirname(stray))
    open(stray, 'wb').write(b'x')
    summary = create_lyft(root, out, progress=False)
    assert summary['store']['skipped'] == 0 and not osp.exists(stray.replace(work, out))


def test_a_bad_out_is_named_before_any_work(synthtown_lyft, tmp_path):
    blocker = tmp_path / 'file'
    blocker.write_text('')
    for out, what in ((blocker, 'is not a folder'), (blocker / 'sub', 'parent folder')):
        proc = run_python(['tools/create_data.py', 'lyft', '--root', synthtown_lyft[0],
                           '--out', str(out)], timeout=120, check=False)
        assert proc.returncode == 2 and 'Traceback' not in proc.stderr
        assert 'create_data: error: ' in proc.stderr and what in proc.stderr
        assert str(out) in proc.stderr and 'infos' not in proc.stderr   # no bar: no work


def test_a_broken_sample_chain_names_scene_table_and_token(synthtown_lyft, tmp_path):
    root, rows = lyft_tables_copy(synthtown_lyft[0], tmp_path, 'scene',
                              lambda rows: rows[1].update(first_sample_token='f' * 64))
    proc = run_python(['tools/create_data.py', 'lyft', '--root', root, '--out',
                       str(tmp_path / 'out'), '--no-progress'], timeout=300, check=False)
    assert proc.returncode == 2 and 'Traceback' not in proc.stderr
    assert (f"scene {rows[1]['name']} ({rows[1]['token']}): sample {'f' * 64} (its "
            'first_sample_token) is not in the sample table') in proc.stderr
    assert not (tmp_path / 'out').exists()


def test_the_filter_that_emptied_the_tree_is_named(synthtown_lyft, tmp_path):
    def wide(rows):
        for r in rows:
            if r.get('width'):
                r['width'] = 1920
    root, _ = lyft_tables_copy(synthtown_lyft[0], tmp_path, 'sample_data', wide)
    with pytest.raises(ValueError, match=r'no scene left.*by "1920-wide cameras" '
                                         r'\(--keep-1920 keeps them\)'):
        create_lyft(root, str(tmp_path / 'out'), progress=False)


def test_split_none_keeps_every_frame_of_a_drive_in_one_file(synthtown_lyft, lyft_db, tmp_path):
    out = str(tmp_path / 'out')
    proc = run_python(['tools/create_data.py', 'lyft', '--root', synthtown_lyft[0], '--out',
                       out, '--split', 'none', '--min-traversals', '0', '--no-progress'],
                      timeout=300)
    assert sorted(f for f in os.listdir(out) if f.endswith('.pkl')) == ['lyft_infos_all.pkl']
    data = infos(out, 'lyft', 'all')
    assert len(data['data_list']) == len(lyft_db.sample)          # every frame of the tree
    assert {x['token'] for x in data['data_list']} == {s['token'] for s in lyft_db.sample}
    empty = [x for x in data['data_list'] if not x['past_traversals']]
    assert empty and len(empty) < len(data['data_list'])         # kept, with no history
    summary = json.loads(proc.stdout[proc.stdout.index('{'):])
    assert summary['splits']['all']['kept'] == len(data['data_list'])
    # the frames without history load as masked traversals
    init_default_scope('mmdet3d')
    ds = DATASETS.build(dict(type='LyftResplitDataset', data_root=osp.join(
        synthtown_lyft[0], 'v1.01-train'), ann_file=osp.join(out, 'lyft_infos_all.pkl'),
        pipeline=[dict(type='LoadPastTraversals', num_traversals=2)], test_mode=True))
    idx = next(i for i, x in enumerate(data['data_list']) if not x['past_traversals'])
    assert ds[idx]['past_mask'].tolist() == [False, False]
    bad = run_python(['tools/create_data.py', 'lyft', '--root', synthtown_lyft[0], '--out',
                      str(tmp_path / 'o2'), '--split', 'date'], timeout=120, check=False)
    assert bad.returncode == 2 and '--split date is not a split of lyft' in bad.stderr


def test_ithaca_split_none_keeps_every_accurate_frame(synthtown_ithaca, tmp_path):
    root, out = synthtown_ithaca[0], str(tmp_path / 'out')
    from asyncdepth_plugin.datasets.converters import create_ithaca365
    summary = create_ithaca365(root, out, split='none', min_traversals=0, progress=False)
    db = Ithaca365Tables(root)
    accurate = [s for s in db.sample if db.is_accurate(db.lidar_of(s))]
    data = infos(out, 'ithaca365', 'all')
    assert len(data['data_list']) == len(accurate) == summary['splits']['all']['kept']
    assert data['metainfo']['split'] == 'all'
    with pytest.raises(ValueError, match='need the date split'):
        create_ithaca365(root, str(tmp_path / 'o2'), split='none', test_dates=['x'])


@pytest.mark.parametrize('protocol', ['counted', 'annotation'])
def test_perfect_predictions_on_the_converted_infos_score_exactly_one(prepared_lyft, tmp_path,
                                                                     protocol):
    """Under the counted protocol the boxes without a point are not evaluated; under the
    authors' (the Lyft tables hold no counts) every annotated box is."""
    from mmdet3d.registry import METRICS
    from mmdet3d.structures import LiDARInstance3DBoxes
    _, out, _ = prepared_lyft
    ann = osp.join(out, 'lyft_infos_test.pkl')
    data = mmengine.load(ann)
    classes = tuple(data['metainfo']['classes'])
    metric = METRICS.build(dict(type='AsyncDepthDetMetric', ann_file=ann, plot_curves=False,
                                empty_class='nan', output_dir=str(tmp_path),
                                gt_point_counts=protocol))
    metric.dataset_meta = dict(classes=classes)
    samples = []
    for f in data['data_list']:
        inst = [i for i in f['instances'] if i['bbox_label_3d'] >= 0
                and (i['num_lidar_pts'] > 0 or protocol == 'annotation')]
        samples.append(dict(sample_idx=f['sample_idx'], token=f['token'], pred_instances_3d=dict(
            bboxes_3d=LiDARInstance3DBoxes(torch.tensor([i['bbox_3d'] for i in inst],
                                                        dtype=torch.float32).reshape(-1, 7)),
            scores_3d=torch.full((len(inst), ), 0.9),
            labels_3d=torch.tensor([i['bbox_label_3d'] for i in inst], dtype=torch.long))))
    assert any(i['num_lidar_pts'] == 0 for f in data['data_list'] for i in f['instances']
               if i['bbox_label_3d'] >= 0)           # the two protocols differ here
    metric.process({}, samples)
    res = metric.evaluate(size=len(samples))
    assert res['AsyncDepth/mAP'] == pytest.approx(1.0)
    assert res['AsyncDepth/ATE'] == pytest.approx(0.0, abs=1e-5)
    assert res['AsyncDepth/DS'] == pytest.approx(1.0, abs=1e-5)


def test_ithaca_dates_sort_in_time_order():
    from asyncdepth_plugin.datasets.converters.ithaca365 import scene_date_key
    names = ['12-19-2021b', '01-17-2022', '12-19-2021', '11-29-2021', '02-03-2022c', 'x']
    assert sorted(names, key=scene_date_key) == [
        '11-29-2021', '12-19-2021', '12-19-2021b', '01-17-2022', '02-03-2022c', 'x']
    assert sorted(['2022-01-17', '2021-12-19'], key=scene_date_key) == ['2021-12-19',
                                                                       '2022-01-17']


def _all_files(root):
    return {osp.relpath(osp.join(d, f), root): osp.getsize(osp.join(d, f))
            for d, _, files in os.walk(root) for f in files}


def test_orphan_temporaries_of_a_kill_are_not_published(synthtown_lyft, prepared_lyft,
                                                        tmp_path, monkeypatch):
    """A kill -9 leaves the dot-file temporaries of the writes it interrupted (a store frame,
    an info file) in OUT.partial: the rerun deletes them before publishing, and the
    summary's byte count is what is on disk."""
    from asyncdepth_plugin.datasets.converters import output as output_mod
    root, clean = synthtown_lyft[0], prepared_lyft[1]
    out = str(tmp_path / 'out')
    real = _interrupt_store_build(output_mod, root, out, monkeypatch)
    work = out + '.partial'
    store_tmp = glob.glob(osp.join(work, 'traversal_store', '*', '*.bin'))[0]
    orphans = [osp.join(osp.dirname(store_tmp), '.' + osp.basename(store_tmp) + '.zpl8p5ty.tmp'),
               osp.join(work, '.lyft_infos_train.pkl.k2j4x9.tmp')]
    for path in orphans:
        with open(path, 'wb') as f:
            f.write(b'\0' * 8192)
    monkeypatch.setattr(output_mod, 'build_store', real)
    summary = create_lyft(root, out, progress=False)
    files = _all_files(out)
    assert not [p for p in files if osp.basename(p).startswith('.')], files
    assert sorted(files) == sorted(_all_files(clean))
    store = {p: n for p, n in files.items() if p.startswith('traversal_store' + os.sep)}
    assert summary['store']['total_bytes'] == sum(store.values())


def test_truncated_lidar_files_read_with_the_fallback_are_counted(synthtown_lyft, tmp_path):
    copy = tmp_path / 'lyft'
    subprocess.run(['cp', '-al', synthtown_lyft[0], str(copy)], check=True)
    victim = sorted(glob.glob(str(copy / 'v1.01-train' / 'lidar' / '*.bin')))[3]
    data = open(victim, 'rb').read()
    os.remove(victim)                               # a hard link: do not edit the original
    with open(victim, 'wb') as f:
        f.write(data[:-8])                          # 2 floats short of a whole point
    with pytest.warns(TruncatedLidarFileWarning):
        summary = create_lyft(str(copy), str(tmp_path / 'out'), progress=False)
    assert summary['fallbacks']['on_truncated'] == 'pad'
    names = summary['fallbacks']['truncated_lidar_file_names']
    assert summary['fallbacks']['truncated_lidar_files'] == len(names)
    assert names == [victim]
    assert json.load(open(tmp_path / 'out' / 'summary.json'))['fallbacks'] == \
        summary['fallbacks']
