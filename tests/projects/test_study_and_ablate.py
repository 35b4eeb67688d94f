"""The study (projects.synthtown_study.tools.study) end to end on SynthTown tiny (a few
iterations), its resumption after a failure, and the ablation cells of its ablate tool."""
import json
import os
import os.path as osp

import mmengine
import pytest
import torch
from conftest import REPO, run_python
from mmcv.transforms import Compose
from mmengine.config import Config
from mmengine.registry import init_default_scope

from projects.synthtown_study.synthtown_study import ablate, study
from projects.synthtown_study.synthtown_study.ablate import AblationCell, _cell_cfg, default_cells

ASYNCDEPTH = osp.join(REPO, 'configs', 'asyncdepth', 'fcos3d-asyncdepth_r18-scratch_fpn_head-'
                      'gn_1xb4-3000it_synthtown-lyft-mono3d.py')
CONFIGS = osp.join(REPO, 'configs')
CELLS = [AblationCell('traversals', num_traversals=0), AblationCell('traversals', 5),
         AblationCell('noise', sigma_t=0.0, sigma_r=0.0),
         AblationCell('noise', sigma_t=0.2, sigma_r=1.0)]


def test_default_grid_is_the_papers():
    cells = default_cells()
    assert [c.num_traversals for c in cells if c.table == 'traversals'] == [0, 1, 2, 5]
    noise = {(c.sigma_t, c.sigma_r) for c in cells if c.table == 'noise'}
    assert noise == {(t, r) for t in (0.0, 0.1, 0.2) for r in (0.0, 0.1, 1.0)}
    # the clean noise cell is the N_max = 5 cell: evaluated once
    assert len({c.key(5) for c in cells}) == 12


def test_cell_settings_reach_the_test_pipeline():
    init_default_scope('mmdet3d')
    cfg = Config.fromfile(ASYNCDEPTH)
    for cell, n, noise in ((AblationCell('traversals', num_traversals=2), 2, (0.0, 0.0)),
                           (AblationCell('noise', sigma_t=0.1, sigma_r=1.0), 5, (0.1, 1.0))):
        steps = {type(t).__name__: t for t in
                 Compose(_cell_cfg(cfg, cell, seed=3).test_dataloader.dataset.pipeline
                         ).transforms}
        assert steps['LoadPastTraversals'].num_traversals == n
        assert steps['LoadPastTraversals'].select == 'first'
        noise_step = steps['PastTraversalNoise']
        assert (noise_step.sigma_t, noise_step.sigma_r, noise_step.seed) == (*noise, 3)


def test_study_end_to_end_and_resumes(tmp_path, monkeypatch):
    out = str(tmp_path / 'study')
    calls = []
    real_eval = study.evaluate_model

    def failing_once(*args, **kwargs):
        calls.append(kwargs.get('method'))
        if len(calls) == 1:
            raise RuntimeError('injected failure after the first training')
        return real_eval(*args, **kwargs)

    monkeypatch.setattr(study, 'evaluate_model', failing_once)
    # every 13th test frame: a few frames of every test scene (the bootstrap resamples
    # scenes); the past-only history too (buckets of earlier drives)
    kw = dict(preset='tiny', fmt='lyft', seed=0, iters=2, eval_frame_stride=13,
              ablation_cells=CELLS, figures=1, workers=1, progress=False,
              configs_dir=CONFIGS, test_histories=('any', 'past'))
    with pytest.raises(RuntimeError, match='injected'):
        study.run_study(out, **kw)
    ckpt = osp.join(out, 'train', 'fcos3d', 'iter_2.pth')
    assert osp.isfile(ckpt)
    mtime = os.stat(ckpt).st_mtime_ns
    assert not osp.exists(osp.join(out, 'results.md'))

    res = study.run_study(out, **kw)
    assert os.stat(ckpt).st_mtime_ns == mtime               # not trained again
    assert calls == ['fcos3d', 'fcos3d', 'fcos3d@past', 'fcos3d-asyncdepth',
                     'fcos3d-asyncdepth@past']
    assert res['checkpoints']['fcos3d'] == ckpt            # what the demo's drive step uses
    assert set(res['configs']) == set(res['checkpoints']) == {'fcos3d', 'fcos3d-asyncdepth'}
    rows = res['rows']['fcos3d']
    assert [r['labels'] for r in rows] == [['fcos3d'], ['fcos3d-asyncdepth']]
    for r in rows:
        assert 0.0 <= r['mAP'] <= 1.0 and 0.0 <= r['DS'] <= 1.0
    saved = json.load(open(res['json']))
    assert set(saved['gains']['fcos3d']) >= {'mAP', 'mAP_0-30', 'mAP_30-50', 'DS'}
    text = open(res['results']).read()
    assert 'N_max = 0' in text and '0.2 m' in text and 'fcos3d-asyncdepth' in text
    # every gain with its paired bootstrap interval over the test scenes
    for key in ('fcos3d', 'fcos3d@past'):
        iv = saved['gain_intervals'][key]['fcos3d-asyncdepth']
        assert iv['num_groups'] >= 2 and iv['num_resamples'] == 1000
        assert iv['low'] <= iv['gain'] <= iv['high']
        assert iv['gain'] == pytest.approx(saved['gains'][key]['mAP'], abs=1e-6)
    assert text.count('paired bootstrap interval') == 2
    # past-only history: every test frame kept, scored per bucket of earlier drives
    by = saved['history_buckets']['fcos3d@past']
    assert set(by) == {'fcos3d@past', 'fcos3d-asyncdepth@past'}
    base, ad = by['fcos3d@past'], by['fcos3d-asyncdepth@past']
    assert list(base) == ['0', '1', '2', '3+']
    frames = [base[b]['num_frames'] for b in base]
    assert frames[0] > 0 and frames == [ad[b]['num_frames'] for b in base]
    evaluated = json.load(open(osp.join(out, 'eval', 'fcos3d_at_past', 'metrics.json')))
    assert sum(frames) == sum(1 for _ in range(0, len(mmengine.load(osp.join(
        out, 'data', 'synthtown-lyft-resplit-past', 'lyft_infos_test.pkl'))['data_list']), 13))
    assert 'by_history' in evaluated and '| earlier drives |' in text
    assert all(osp.getsize(p) > 5000 for p in saved['history_plots'])
    assert len(res['figures']) == 2 and all(osp.getsize(f) > 10000 for f in res['figures'])

    # the ablation keeps finished cells: remove one, and only that one is evaluated again
    cells = sorted(os.listdir(osp.join(out, 'ablate', 'fcos3d', 'cells')))
    assert len(cells) == 3                                   # clean cell evaluated once
    os.remove(osp.join(out, 'ablate', 'fcos3d', 'cells', cells[0]))
    again = []
    real_ablate_eval = ablate.evaluate_model
    monkeypatch.setattr(ablate, 'evaluate_model',
                        lambda *a, **k: again.append(k['method']) or real_ablate_eval(*a, **k))
    study.run_study(out, **kw)
    assert again == [cells[0][:-len('.json')]]
    with pytest.raises(ValueError, match='another --out'):
        study.run_study(out, **dict(kw, seed=1))
    with pytest.raises(ValueError, match='another --out'):    # another drive count
        study.run_study(out, **dict(kw, drives=3))
    with pytest.raises(ValueError, match='drives must be'):
        study.run_study(str(tmp_path / 'other'), **dict(kw, drives=1))
    assert not osp.exists(tmp_path / 'other')

    # tools/visualize.py on the study's checkpoints: Figure 1 and Figure S1
    base_cfg = ASYNCDEPTH.replace('asyncdepth/fcos3d-asyncdepth_', 'fcos3d/fcos3d_')
    figs = str(tmp_path / 'figs')
    proc = run_python(['tools/visualize.py', ASYNCDEPTH, '--checkpoint',
                       osp.join(out, 'train', 'fcos3d-asyncdepth', 'iter_2.pth'),
                       '--baseline-config', base_cfg, '--baseline-checkpoint', ckpt,
                       '--index', '3', '--out', figs, '--cfg-options',
                       f'data_root={out}/data/'], timeout=600)
    assert sorted(os.listdir(figs)) == ['sample00003_fig1_depth.png',
                                        'sample00003_figS1_detections.png']
    assert 'written' in proc.stdout


def test_study_runs_the_lift_splat_pair(tmp_path, monkeypatch):
    """The Lift-Splat pair, a second baseline seed, and the same checkpoints evaluated
    again on the past-only test history."""
    seen = []
    real_eval = study.evaluate_model

    def recording(model, cfg, *args, **kwargs):
        seen.append((kwargs['method'], cfg.test_dataloader.dataset.ann_file,
                     cfg.test_evaluator.ann_file))
        return real_eval(model, cfg, *args, **kwargs)

    monkeypatch.setattr(study, 'evaluate_model', recording)
    out = str(tmp_path / 'study')
    res = study.run_study(out, preset='tiny', fmt='lyft', seed=0,
                          detectors=['lss'], iters=2, max_eval_samples=2,
                          ablation_cells=CELLS[:1], figures=1, workers=1, progress=False,
                          configs_dir=CONFIGS, baseline_seeds=[1], asyncdepth_seeds=[1],
                          test_histories=('any', 'past'))
    names = ['lss', 'lss-asyncdepth', 'lss-seed1', 'lss-asyncdepth-seed1']
    assert [r['labels'] for r in res['rows']['lss']] == [[n] for n in names]
    assert [r['labels'] for r in res['rows']['lss@past']] == [[f'{n}@past'] for n in names]
    assert all(0.0 <= r['DS'] <= 1.0 for r in res['rows']['lss'])
    # the past rows are the same checkpoints on the past-only infos (dataset and metric)
    for method, ann_file, metric_ann in seen:
        infos = ('synthtown-lyft-resplit-past/' if method.endswith('@past') else
                 'synthtown-lyft-resplit/')
        assert ann_file == infos + 'lyft_infos_test.pkl'
        assert metric_ann == osp.join(out, 'data', infos, 'lyft_infos_test.pkl')
    assert sorted(m for m, _, _ in seen) == sorted(names + [f'{n}@past' for n in names])
    infos = mmengine.load(osp.join(out, 'data', 'synthtown-lyft-resplit-past',
                                  'lyft_infos_test.pkl'))
    assert infos['metainfo']['history'] == 'past' and infos['data_list']
    for info in infos['data_list']:
        for trav in info['past_traversals']:
            assert max(trav['timestamps']) < info['timestamp']
    # the extra seed trained another baseline from the same config
    w0, w1 = (torch.load(res['checkpoints'][n], map_location='cpu', weights_only=False)
              ['state_dict'] for n in ('lss', 'lss-seed1'))
    assert w0.keys() == w1.keys() and any(not torch.equal(w0[k], w1[k]) for k in w0)
    saved = json.load(open(res['json']))
    assert saved['baseline_seed_spread']['lss'] == pytest.approx(
        abs(res['rows']['lss'][0]['mAP'] - res['rows']['lss'][2]['mAP']))
    # the second AsyncDepth seed: its own checkpoint, its spread, and compared with the
    # baseline of its seed (the bootstrap stage names that pair)
    a0, a1 = (torch.load(res['checkpoints'][n], map_location='cpu', weights_only=False)
              ['state_dict'] for n in ('lss-asyncdepth', 'lss-asyncdepth-seed1'))
    assert any(not torch.equal(a0[k], a1[k]) for k in a0)
    sg = saved['seed_gains']['lss']
    assert sg['seeds'] == [0, 1] and len(sg['gains']) == 2
    assert saved['units']['seed_gains'] == 'mAP points'
    assert sg['asyncdepth_spread'] == pytest.approx(
        100 * abs(res['rows']['lss'][1]['mAP'] - res['rows']['lss'][3]['mAP']))
    assert list(saved['gain_intervals']['lss']) == [
        'lss-asyncdepth', 'lss-asyncdepth-seed1']
    assert 'Gain per training seed' in open(res['results']).read()
    text = open(res['results']).read()
    assert 'lss-seed1@past' in text and 'past-only history' in text
    # the second seed's bucket gains are over the baseline of its own seed
    assert saved['history_bucket_baselines']['lss@past'] == {
        'lss-asyncdepth-seed1@past': 'lss-seed1@past'}
    assert 'gain over lss-seed1@past' in text
    assert osp.isfile(osp.join(out, 'train', 'lss-asyncdepth', 'iter_2.pth'))
    assert res['figures'] == []                # the pictures draw monocular samples only
    with pytest.raises(ValueError, match='baseline_seeds'):
        study.run_study(out, preset='tiny', fmt='lyft', seed=0, detectors=['lss'], iters=2,
                        configs_dir=CONFIGS, baseline_seeds=[0])
    with pytest.raises(ValueError, match='asyncdepth_seeds'):
        study.run_study(out, preset='tiny', fmt='lyft', seed=0, detectors=['lss'], iters=2,
                        configs_dir=CONFIGS, asyncdepth_seeds=[1, 1])
    with pytest.raises(ValueError, match='test_histories'):
        study.run_study(out, preset='tiny', fmt='lyft', seed=0, detectors=['lss'], iters=2,
                        configs_dir=CONFIGS, test_histories=('future', ))


def test_the_study_runs_config_files(tmp_path):
    """Every run is a config file: --pair / --variant give paths, checked before any work."""
    from projects.synthtown_study.tools.study import parse_args
    base = osp.join(study.STUDY_CONFIGS, 'fcos3d', 'fcos3d_r18-scratch_fpn_head-gn_1xb4-1600it_'
                    'synthtown-lyft-2cls-mono3d.py')
    ad = base.replace('/fcos3d/fcos3d_', '/asyncdepth/fcos3d-asyncdepth_')
    assert osp.isfile(base) and osp.isfile(ad)
    a = parse_args(['--out', str(tmp_path), '--pair', 'fcos3d', base, ad,
                    '--variant', 'fcos3d', 'nearest', ad])
    assert a.pair == [['fcos3d', base, ad]] and a.variant == [['fcos3d', 'nearest', ad]]
    assert a.preset == 'study'
    out = str(tmp_path / 'study')
    with pytest.raises(FileNotFoundError, match='nope.py'):
        study.run_study(out, preset='tiny', pairs=dict(fcos3d=(base, str(tmp_path / 'nope.py'))))
    with pytest.raises(KeyError, match='lss'):
        study.run_study(out, preset='tiny', pairs=dict(fcos3d=(base, ad)),
                        variants=dict(lss=dict(nearest=ad)))
    assert not osp.exists(out)                               # refused before any work
    pairs = study.resolve_pairs(None, ['fcos3d'], CONFIGS, 'ithaca365')
    assert pairs['fcos3d'][1].endswith('fcos3d-asyncdepth_r18-scratch_fpn_head-gn_1xb4-'
                                       '3000it_synthtown-ithaca365-mono3d.py')
