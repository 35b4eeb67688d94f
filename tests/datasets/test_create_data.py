"""tools/create_data.py on SynthTown tiny: splits, traversal index, store, boxes, bad input."""
import glob
import hashlib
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
from lyft_dataset_sdk.lyftdataset import LyftDataset
from mmdet3d.registry import DATASETS
from mmengine.registry import init_default_scope
from pyquaternion import Quaternion

from asyncdepth_plugin.datasets import Ithaca365Tables, load_lidar_bin
from asyncdepth_plugin.datasets.converters import create_lyft, sensor_poses
from asyncdepth_plugin.datasets.lidar_io import TruncatedLidarFileWarning
from asyncdepth_plugin.datasets.traversals import build_store as build_store_mod
from asyncdepth_plugin.datasets.traversals.build_store import build_store
from asyncdepth_plugin.datasets.traversals.store import frame_path, read_frame
from asyncdepth_plugin.structures import transform_lidar_boxes


def infos(out, name, split):
    return mmengine.load(osp.join(out, f'{name}_infos_{split}.pkl'))


@pytest.fixture(scope='module')
def lyft_db(synthtown_lyft):
    root = osp.join(synthtown_lyft[0], 'v1.01-train')
    return LyftDataset(data_path=root, json_path=osp.join(root, 'v1.01-train'), verbose=False)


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


@pytest.mark.parametrize('name,offsets', [('lyft', (0, -20, 20)), ('ithaca365', (0, 10, 20))])
def test_every_sample_has_two_traversals_at_the_offsets(prepared_lyft, prepared_ithaca, name,
                                                        offsets):
    _, out, _ = prepared_lyft if name == 'lyft' else prepared_ithaca
    store = osp.join(out, 'traversal_store')
    checked = 0
    for split in ('train', 'test'):
        for f in infos(out, name, split)['data_list']:
            cur = np.asarray(f['ego2global'])[:2, 3]
            assert len(f['past_traversals']) >= 2
            for t in f['past_traversals']:
                assert t['scene'] != f['scene'] and len(t['frames']) == len(offsets)
                # poses in the store are LiDAR poses; compare ego-to-ego through lidar2ego
                l2e = np.asarray(f['lidar_points']['lidar2ego'])
                xy = [(read_frame(store, tok)[1] @ np.linalg.inv(l2e))[:2, 3]
                      for tok in t['frames']]
                assert np.linalg.norm(xy[0] - cur) <= 3.0
                for off, p in zip(offsets[1:], xy[1:]):
                    assert abs(np.linalg.norm(p - xy[0]) - abs(off)) <= 3.0
                checked += 1
    assert checked > 50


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


def test_boxes_to_lidar_and_back_match_the_annotations(prepared_lyft, lyft_db):
    _, out, _ = prepared_lyft
    n = 0
    for f in infos(out, 'lyft', 'test')['data_list'][::7]:
        l2g = np.asarray(f['ego2global']) @ np.asarray(f['lidar_points']['lidar2ego'])
        # the Lyft LiDAR is yawed ~180 degrees from ego: the conversion must handle it
        assert np.asarray(f['lidar_points']['lidar2ego'])[0, 0] < -0.99
        for inst in f['instances']:
            g = transform_lidar_boxes(np.array([inst['bbox_3d']]), l2g)[0]
            a = lyft_db.get('sample_annotation', inst['ann_token'])
            np.testing.assert_allclose(g[:2], a['translation'][:2], atol=1e-6)
            # the annotated centre itself, through the tilted LiDAR of a graded road
            assert g[2] + a['size'][2] / 2 == pytest.approx(a['translation'][2], abs=1e-6)
            np.testing.assert_allclose(g[3:6], [a['size'][1], a['size'][0], a['size'][2]])
            yaw = Quaternion(a['rotation']).yaw_pitch_roll[0]
            assert np.cos(g[6] - yaw) == pytest.approx(1.0, abs=1e-6)
            n += 1
    assert n > 20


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


def test_truncated_bin_warns_or_errors_with_the_file_named(tmp_path):
    path = tmp_path / 'host-a011_lidar1.bin'
    np.arange(5 * 3 + 2, dtype=np.float32).tofile(path)
    with pytest.warns(TruncatedLidarFileWarning, match='host-a011_lidar1.bin.*zero-padding'):
        pts = load_lidar_bin(str(path), 5)
    assert pts.shape == (4, 5) and pts[-1, 2:].tolist() == [0, 0, 0]
    with pytest.warns(TruncatedLidarFileWarning, match='dropping'):
        assert load_lidar_bin(str(path), 5, 'trim').shape == (3, 5)
    with pytest.raises(ValueError, match='host-a011_lidar1.bin'):
        load_lidar_bin(str(path), 5, 'error')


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


def test_output_is_complete_or_absent_and_a_rerun_resumes(synthtown_lyft, prepared_lyft,
                                                          tmp_path, monkeypatch):
    from asyncdepth_plugin.datasets.converters import create as create_mod
    root, clean = synthtown_lyft[0], prepared_lyft[1]
    out = str(tmp_path / 'out')
    real = create_mod.build_store

    def killed(jobs, store_dir, *args, **kwargs):
        real(jobs[:5], store_dir, *args, **kwargs)
        raise KeyboardInterrupt
    monkeypatch.setattr(create_mod, 'build_store', killed)
    with pytest.raises(KeyboardInterrupt):
        create_lyft(root, out, progress=False)
    # nothing at OUT: training cannot start on half a store, and says why
    assert not osp.exists(out) and osp.isdir(out + '.partial')
    with pytest.raises(FileNotFoundError, match=r'out\.partial exists.*interrupted'):
        DATASETS.build(dict(type='LyftResplitDataset', data_root=osp.join(root, 'v1.01-train'),
                            ann_file=osp.join(out, 'lyft_infos_train.pkl'), pipeline=[]))
    monkeypatch.setattr(create_mod, 'build_store', real)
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


def test_lidar_boxes_and_point_counts_match_the_devkit(prepared_lyft, lyft_db):
    """LiDAR-frame boxes against lyft_dataset_sdk's own (``get_sample_data``: annotated
    centre, sensor frame), and the point counts, which the Lyft tables leave at -1 as the
    real ones do, against mmcv's points_in_boxes_cpu on the keyframe sweep."""
    from mmcv.ops import points_in_boxes_cpu
    from mmdet3d.structures import LiDARInstance3DBoxes
    raw, out, _ = prepared_lyft
    frames = infos(out, 'lyft', 'train')['data_list'][::9]
    checked, with_points, tilted = 0, 0, 0
    for f in frames:
        sample = lyft_db.get('sample', f['token'])
        _, boxes, _ = lyft_db.get_sample_data(sample['data']['LIDAR_TOP'])
        by_token = {b.token: b for b in boxes}
        pts = load_lidar_bin(osp.join(raw, 'v1.01-train', f['lidar_points']['lidar_path']), 5)
        for inst in f['instances']:
            ref = by_token[inst['ann_token']]
            assert lyft_db.get('sample_annotation', inst['ann_token'])['num_lidar_pts'] == -1
            mine = LiDARInstance3DBoxes(np.array([inst['bbox_3d']]))
            np.testing.assert_allclose(mine.gravity_center.numpy()[0], ref.center, atol=1e-4)
            w, l, h = ref.wlh
            np.testing.assert_allclose(inst['bbox_3d'][3:6], [l, w, h], atol=1e-6)
            # the heading of the box's length axis in the LiDAR frame (pyquaternion's
            # yaw_pitch_roll, which mmdet3d's converter uses, decomposes Rx Ry Rz instead
            # and differs by ~2e-3 rad under the LiDAR's tilt; docs/data_preparation.md)
            rot = ref.orientation.rotation_matrix
            yaw = np.arctan2(rot[1, 0], rot[0, 0])
            tilted += rot[2, 2] < np.cos(np.deg2rad(0.5))    # the box tilted in the LiDAR
            assert abs(np.sin((inst['bbox_3d'][6] - yaw) / 2)) < 5e-4      # 1e-3 rad
            assert abs(np.sin((yaw - ref.orientation.yaw_pitch_roll[0]) / 2)) < 5e-3
            bottom = np.array([[*ref.center[:2], ref.center[2] - h / 2, l, w, h, yaw]])
            n = points_in_boxes_cpu(torch.tensor(pts[None, :, :3]),
                                    torch.tensor(bottom[None], dtype=torch.float32))
            assert inst['num_lidar_pts'] == int(n.sum())
            assert inst['num_lidar_pts_source'] == 'keyframe sweep'
            checked += 1
            with_points += inst['num_lidar_pts'] > 0
    assert checked > 20 and 0 < with_points < checked
    assert tilted > checked // 4            # SynthTown's boxes lie on graded roads


def test_perfect_predictions_on_the_converted_infos_score_exactly_one(prepared_lyft, tmp_path):
    from mmdet3d.registry import METRICS
    from mmdet3d.structures import LiDARInstance3DBoxes
    _, out, _ = prepared_lyft
    ann = osp.join(out, 'lyft_infos_test.pkl')
    data = mmengine.load(ann)
    classes = tuple(data['metainfo']['classes'])
    metric = METRICS.build(dict(type='AsyncDepthDetMetric', ann_file=ann, plot_curves=False,
                                empty_class='nan', output_dir=str(tmp_path)))
    metric.dataset_meta = dict(classes=classes)
    samples = []
    for f in data['data_list']:
        inst = [i for i in f['instances'] if i['bbox_label_3d'] >= 0 and i['num_lidar_pts'] > 0]
        samples.append(dict(sample_idx=f['sample_idx'], token=f['token'], pred_instances_3d=dict(
            bboxes_3d=LiDARInstance3DBoxes(torch.tensor([i['bbox_3d'] for i in inst],
                                                        dtype=torch.float32).reshape(-1, 7)),
            scores_3d=torch.full((len(inst), ), 0.9),
            labels_3d=torch.tensor([i['bbox_label_3d'] for i in inst], dtype=torch.long))))
    metric.process({}, samples)
    res = metric.evaluate(size=len(samples))
    assert res['AsyncDepth/mAP'] == pytest.approx(1.0)
    assert res['AsyncDepth/ATE'] == pytest.approx(0.0, abs=1e-5)
    assert res['AsyncDepth/DS'] == pytest.approx(1.0, abs=1e-5)


def test_ithaca_dates_sort_in_time_order():
    from asyncdepth_plugin.datasets.converters.create import scene_date_key
    names = ['12-19-2021b', '01-17-2022', '12-19-2021', '11-29-2021', '02-03-2022c', 'x']
    assert sorted(names, key=scene_date_key) == [
        '11-29-2021', '12-19-2021', '12-19-2021b', '01-17-2022', '02-03-2022c', 'x']
    assert sorted(['2022-01-17', '2021-12-19'], key=scene_date_key) == ['2021-12-19',
                                                                       '2022-01-17']


def test_ithaca_bestpos_is_read_with_the_devkit_flat_keys():
    sd = {'token': 'sd1', 'bestpos': {'field.pos_type.type': 56, 'field.hgt_stdev': 0.02}}
    assert Ithaca365Tables.is_accurate(sd) and Ithaca365Tables.hgt_stdev(sd) == 0.02
    assert not Ithaca365Tables.is_accurate(dict(sd, bestpos={'field.pos_type.type': 16}))
    nested = {'token': 'sd2', 'bestpos': {'field': {'pos_type': {'type': 56}}}}
    with pytest.raises(KeyError, match="sample_data sd2: no bestpos field 'field.pos_type"):
        Ithaca365Tables.is_accurate(nested)


def _all_files(root):
    return {osp.relpath(osp.join(d, f), root): osp.getsize(osp.join(d, f))
            for d, _, files in os.walk(root) for f in files}


def test_orphan_temporaries_of_a_kill_are_not_published(synthtown_lyft, prepared_lyft,
                                                        tmp_path, monkeypatch):
    """A kill -9 leaves the dot-file temporaries of the writes it interrupted (a store frame,
    an info file) in OUT.partial: the rerun deletes them before publishing, and the
    summary's byte count is what is on disk."""
    from asyncdepth_plugin.datasets.converters import create as create_mod
    root, clean = synthtown_lyft[0], prepared_lyft[1]
    out = str(tmp_path / 'out')
    real = create_mod.build_store

    def killed(jobs, store_dir, *args, **kwargs):
        real(jobs[:5], store_dir, *args, **kwargs)
        raise KeyboardInterrupt
    monkeypatch.setattr(create_mod, 'build_store', killed)
    with pytest.raises(KeyboardInterrupt):
        create_lyft(root, out, progress=False)
    work = out + '.partial'
    store_tmp = glob.glob(osp.join(work, 'traversal_store', '*', '*.bin'))[0]
    orphans = [osp.join(osp.dirname(store_tmp), '.' + osp.basename(store_tmp) + '.zpl8p5ty.tmp'),
               osp.join(work, '.lyft_infos_train.pkl.k2j4x9.tmp')]
    for path in orphans:
        with open(path, 'wb') as f:
            f.write(b'\0' * 8192)
    monkeypatch.setattr(create_mod, 'build_store', real)
    summary = create_lyft(root, out, progress=False)
    files = _all_files(out)
    assert not [p for p in files if osp.basename(p).startswith('.')], files
    assert sorted(files) == sorted(_all_files(clean))
    store = {p: n for p, n in files.items() if p.startswith('traversal_store' + os.sep)}
    assert summary['store']['total_bytes'] == sum(store.values())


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
                            env=dict(os.environ, PYTHONPATH=osp.dirname(osp.dirname(
                                osp.dirname(osp.abspath(__file__))))))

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
        time.sleep(0.2)
        assert not [w for w in workers if alive(w)], 'pool workers outlived their parent'
        after = count()
        time.sleep(1.0)
        assert count() == after
    finally:
        if proc.poll() is None:
            proc.kill()
        for w in children(proc.pid) + (workers if 'workers' in locals() else []):
            if alive(w):
                os.kill(w, signal.SIGKILL)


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
