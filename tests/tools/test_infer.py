"""tools/infer.py and the inferencer refuse what would run silently wrong (issue 39, items
1-3): an --out that cannot take the outputs (checked before any work), a checkpoint of
another model, non-finite poses and times, a map that cannot answer the drive; frames
without a traversal are counted; --score-thr applies to the JSON as to the video, and
each frame records its traversal count (JSON field, video caption)."""
import copy
import importlib.util
import json
import os
import os.path as osp

import mmengine
import numpy as np
import pytest
from conftest import FAST_NMS, REPO, random_checkpoint

from asyncdepth_plugin.apis import AsyncDepthInferencer, frame_input
from asyncdepth_plugin.apis import inferencer as inferencer_mod
from asyncdepth_plugin.engine import load_config

AD = osp.join(REPO, 'configs', 'asyncdepth',
              'fcos3d-asyncdepth_r18-scratch_fpn_head-gn_1xb4-3000it_synthtown-lyft-mono3d.py')
BASE = osp.join(REPO, 'configs', 'fcos3d',
                'fcos3d_r18-scratch_fpn_head-gn_1xb4-3000it_synthtown-lyft-mono3d.py')
FAST = {k: int(v) for k, v in (kv.split('=') for kv in FAST_NMS)}


def _infer_main():
    spec = importlib.util.spec_from_file_location('infer_tool', osp.join(REPO, 'tools',
                                                                          'infer.py'))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.main


@pytest.fixture(scope='module')
def world(prepared_lyft_past, lyft_map, tmp_path_factory):
    """data_root, map, random checkpoints of both configs, the test drive with the most
    frames that have a past traversal, and its frames as inferencer inputs."""
    raw, out, _ = prepared_lyft_past
    root = tmp_path_factory.mktemp('infer_data')
    os.symlink(raw, root / 'synthtown-lyft')
    os.symlink(out, root / 'synthtown-lyft-resplit')
    data_root = str(root) + '/'
    ckpts = tmp_path_factory.mktemp('ckpts')
    ad = random_checkpoint(AD, str(ckpts / 'ad.pth'), data_root)
    base = random_checkpoint(BASE, str(ckpts / 'base.pth'), data_root)
    infos = mmengine.load(osp.join(out, 'lyft_infos_test.pkl'))['data_list']
    count = {}
    for f in infos:
        count[f['scene']] = count.get(f['scene'], 0) + bool(f['past_traversals'])
    scene = max(sorted(count), key=lambda s: count[s])
    frames = sorted((f for f in infos if f['scene'] == scene), key=lambda f: f['timestamp'])
    inputs = [frame_input(f, osp.join(raw, 'v1.01-train')) for f in frames]
    return dict(data_root=data_root, map=lyft_map, ad=ad, base=base, scene=scene,
                inputs=inputs)


@pytest.fixture(scope='module')
def ad_inferencer(world):
    cfg = load_config(AD, dict(data_root=world['data_root'], **FAST))
    return AsyncDepthInferencer(cfg, world['ad'], map_dir=world['map'], device='cpu')


def _run(argv, capsys):
    rc = _infer_main()(argv)
    return rc, capsys.readouterr()


def test_out_is_checked_before_any_work(tmp_path, capsys):
    # nothing else exists: the checkpoint, the map and the data would fail later
    args = [AD, str(tmp_path / 'no.pth'), '--map', str(tmp_path / 'no-map'), '--drive', 'd0']
    a_file = tmp_path / 'a_file'
    a_file.write_text('x')
    rc, out = _run(args + ['--out', str(a_file)], capsys)
    assert rc == 2 and f'--out {a_file} is a file' in out.err
    if os.geteuid() == 0:               # root writes through permissions: a read-only fs
        locked = '/proc/asyncdepth-infer-out'
    else:
        locked = tmp_path / 'locked'
        locked.mkdir()
        locked.chmod(0o555)
    rc, out = _run(args + ['--out', str(locked)], capsys)
    assert rc == 2 and f'--out {locked} cannot be written' in out.err
    earlier = tmp_path / 'earlier'
    earlier.mkdir()
    (earlier / 'd0.predictions.json').write_text('{}')
    rc, out = _run(args + ['--out', str(earlier)], capsys)
    assert rc == 2 and "holds the outputs of an earlier run of drive 'd0'" in out.err
    assert '--overwrite' in out.err
    # --overwrite passes the check: the next problem (here: no data) is reported
    rc, out = _run(args + ['--out', str(earlier), '--overwrite'], capsys)
    assert rc == 2 and 'not found' in out.err and 'earlier run' not in out.err
    assert (earlier / 'd0.predictions.json').read_text() == '{}'


def test_a_checkpoint_of_another_model_is_refused_naming_it(world, tmp_path, capsys):
    rc, out = _run([AD, world['base'], '--map', world['map'], '--drive', world['scene'],
                    '--out', str(tmp_path / 'o'), '--device', 'cpu', '--cfg-options',
                    f'data_root={world["data_root"]}'], capsys)
    assert rc == 2
    assert f'checkpoint {world["base"]} is not a checkpoint of this model' in out.err
    assert 'depth_featurizer' in out.err                    # what differs, by key group
    assert not os.listdir(tmp_path / 'o')


def test_non_finite_poses_and_times_are_refused_naming_the_frame(world, ad_inferencer):
    frame = copy.deepcopy(world['inputs'][0])
    frame['ego2global'] = np.asarray(frame['ego2global'], float)
    frame['ego2global'][0, 3] = np.nan
    with pytest.raises(ValueError, match=f"frame '{frame['token']}': ego2global is not "
                                         'finite'):
        ad_inferencer(frame)
    frame = dict(copy.deepcopy(world['inputs'][1]), timestamp=float('inf'))
    with pytest.raises(ValueError, match=f"frame '{frame['token']}': timestamp"):
        ad_inferencer.check_drive([world['inputs'][0], frame])


def test_the_map_is_checked_against_the_drive(world, ad_inferencer, monkeypatch):
    frames = world['inputs']
    warnings = []
    monkeypatch.setattr(inferencer_mod, 'print_log',
                        lambda msg, **kw: warnings.append((msg, kw.get('level'))))
    counts = ad_inferencer.check_drive(frames, drive='drive x')
    assert counts == dict(frames=len(frames), outside=0, before=0) and not warnings

    def moved(f, dx=0.0, dt=0.0):
        g = copy.deepcopy(f)
        g['ego2global'] = np.asarray(g['ego2global'], float)
        g['ego2global'][0, 3] += dx
        g['timestamp'] = float(g['timestamp']) + dt
        return g
    far = [moved(f, dx=10_000.0) for f in frames]            # 10 km away
    with pytest.raises(ValueError, match='no frame of drive x can get a past traversal '
                                         'from the map: the map .* covers x'):
        ad_inferencer.check_drive(far, drive='drive x')
    early = [moved(f, dt=-1e7) for f in frames]              # before every mapped drive
    with pytest.raises(ValueError, match='Is the map of this place'):
        ad_inferencer.check_drive(early, drive='drive x')
    half = len(frames) // 2
    counts = ad_inferencer.check_drive(far[:half] + frames[half:], drive='drive x')
    assert counts['outside'] == half and counts['before'] == 0
    assert len(warnings) == 1 and warnings[0][1] == 30
    assert f'{half} of {len(frames)} frames are outside the mapped area' in warnings[0][0]
    # a call whose frames got no traversal warns with the count
    warnings.clear()
    res = ad_inferencer(far[:2])['predictions']
    assert [r['num_traversals'] for r in res] == [0, 0]
    assert any('2 of 2 frames had no past traversal' in m and lvl == 30
               for m, lvl in warnings)


def test_score_thr_and_traversal_counts_in_the_json_and_the_video(world, tmp_path,
                                                                  monkeypatch):
    from asyncdepth_plugin.apis import drive as drive_mod
    captions = []
    real = drive_mod.draw_drive_frame
    monkeypatch.setattr(drive_mod, 'draw_drive_frame',
                        lambda *a, **k: captions.append(a[7]) or real(*a, **k))
    cfg = load_config(AD, dict(data_root=world['data_root'], **FAST))
    inf = AsyncDepthInferencer(cfg, world['ad'], map_dir=world['map'], device='cpu')
    raw = inf(world['inputs'][0])['predictions'][0]
    thr = float(np.median(raw['scores_3d']))
    res = drive_mod.run_drive(cfg, world['ad'], world['map'], world['scene'],
                              str(tmp_path / 'out'), max_frames=2, progress=False,
                              device='cpu', score_thr=thr)
    assert res['predictions'] == str(tmp_path / 'out' / f'{world["scene"]}.predictions.json')
    data = json.load(open(res['predictions']))
    assert data['score_thr'] == thr and len(captions) == len(data['frames']) == 2
    # the JSON holds the boxes from --score-thr up, as many as the video may draw
    assert len(data['frames'][0]['scores_3d']) == int((raw['scores_3d'] >= thr).sum())
    assert len(data['frames'][0]['scores_3d']) < len(raw['scores_3d'])
    for rec, cap in zip(data['frames'], captions):
        assert all(s >= thr for s in rec['scores_3d'])
        assert rec['num_traversals'] == len(rec['traversals'])
        assert cap.endswith(f'traversals={rec["num_traversals"]}')
    assert res['frames_without_traversals'] == sum(r['num_traversals'] == 0
                                                   for r in data['frames'])
