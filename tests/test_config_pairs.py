"""The configs say what runs: every config builds the same with mmengine's stock Runner as
with the plugin's tools; a baseline has no AsyncDepth key; every AsyncDepth config is its
baseline plus the AsyncDepth pieces of configs/_base_/asyncdepth/, and differs from it by
the depth branch alone."""
import glob
import os.path as osp

import pytest
from conftest import REPO
from mmengine.config import Config
from mmengine.runner import Runner

from asyncdepth_plugin.engine import build_runner, find_transforms, load_config

ASYNCDEPTH_STEPS = {'LoadPastTraversals', 'PastTraversalNoise', 'AsyncDepthRenderer'}
# what only an AsyncDepth config may hold (keys and step types, anywhere in the config)
ASYNCDEPTH_WORDS = ASYNCDEPTH_STEPS | {'past_depth', 'past_mask', 'depth_featurizer',
                                       'depth_featurizers', 'FusionConcat', 'fusion',
                                       'num_traversals', 'depth_branch', 'past_train',
                                       'past_test', 'render'}
PIECES = sorted(glob.glob(osp.join(REPO, 'configs', '_base_', 'asyncdepth', '*.py')))
# a stock component's own keys that share a name with an AsyncDepth word: PGDHead's
# depth_branch (the convs of its depth classifier), not the AsyncDepth branch
OWN_KEYS = {'PGDHead': {'depth_branch'}}
# detector prefix -> (baseline model type, AsyncDepth model type); mmdet3d's PGD is its
# FCOSMono3D detector with PGDHead
DETECTORS = {'fcos3d': ('FCOSMono3D', 'AsyncDepthFCOSMono3D'),
             'lss': ('LSSDetector', 'AsyncDepthLSSDetector'),
             'pgd': ('FCOSMono3D', 'AsyncDepthFCOSMono3D')}
PAIRS = sorted(p for det in DETECTORS for p in glob.glob(
    osp.join(REPO, 'configs', 'asyncdepth', f'{det}-asyncdepth_*')))
BASELINES = sorted(p for det in DETECTORS
                   for p in glob.glob(osp.join(REPO, 'configs', det, '*.py')))
CONFIGS = sorted(p for p in glob.glob(osp.join(REPO, 'configs', '**', '*.py'), recursive=True)
                 if '_base_' not in p)


def detector_of(path):
    return osp.basename(path).split('-asyncdepth_')[0]


def baseline_of(path):
    det = detector_of(path)
    return osp.join(REPO, 'configs', det,
                    osp.basename(path).replace(f'{det}-asyncdepth_', f'{det}_'))


def words(obj):
    """Every dict key and string value in a config, nested (a component's OWN_KEYS
    aside)."""
    if isinstance(obj, dict):
        own = OWN_KEYS.get(obj.get('type'), set())
        return {str(k) for k in obj if k not in own} | {w for v in obj.values()
                                                          for w in words(v)}
    if isinstance(obj, (list, tuple)):
        return {w for v in obj for w in words(v)}
    return {obj} if isinstance(obj, str) else set()


def strip_asyncdepth(cfg):
    d = cfg.to_dict()
    # a stage-2 config starts from its own arm's stage-1 checkpoint
    # (tests/test_paper_configs.py)
    d.pop('load_from', None)
    for key in {k for piece in PIECES for k in Config.fromfile(piece).keys()}:
        d.pop(key, None)
    model = d['model']
    assert model.pop('type') in {t for pair in DETECTORS.values() for t in pair}
    model.pop('depth_featurizer', None)
    model.pop('fusion', None)
    for loader in ('train_dataloader', 'val_dataloader', 'test_dataloader'):
        ds = d[loader]['dataset']
        ds['pipeline'] = [dict(t) for t in ds['pipeline'] if t['type'] not in ASYNCDEPTH_STEPS]
    return d


def test_there_are_pairs():
    assert sum(detector_of(p) == 'fcos3d' for p in PAIRS) >= 4
    assert sum(detector_of(p) == 'lss' for p in PAIRS) >= 4
    assert sum(detector_of(p) == 'pgd' for p in PAIRS) >= 1


@pytest.mark.parametrize('path', BASELINES, ids=osp.basename)
def test_a_baseline_holds_no_asyncdepth_key(path):
    found = words(Config.fromfile(path).to_dict()) & ASYNCDEPTH_WORDS
    assert not found, f'{osp.basename(path)} holds AsyncDepth keys {sorted(found)}'


@pytest.mark.parametrize('path', PAIRS, ids=osp.basename)
def test_pair_differs_by_the_depth_branch_only(path):
    base_path = baseline_of(path)
    assert osp.isfile(base_path), f'no baseline beside {path}'
    ad, base = (Config.fromfile(p) for p in (path, base_path))
    base_type, ad_type = DETECTORS[detector_of(path)]
    assert ad.model.type == ad_type and base.model.type == base_type
    for which in ('train', 'test'):
        assert len(find_transforms(ad, 'AsyncDepthRenderer', which)) >= 1
        assert [t.num_traversals for t in find_transforms(ad, 'LoadPastTraversals', which)
                ] == [ad.num_traversals] * (1 if which == 'train' else 2)
    a, b = strip_asyncdepth(ad), strip_asyncdepth(base)
    differing = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
    assert differing == [], f'{osp.basename(path)} and its baseline differ in {differing}'


@pytest.mark.parametrize('path', CONFIGS, ids=osp.basename)
def test_the_evaluator_scores_the_test_dataset(path):
    cfg = Config.fromfile(path)
    ds = cfg.test_dataloader.dataset
    for name in ('test_evaluator', 'val_evaluator'):
        ev = cfg[name]
        if ev.get('type') == 'AsyncDepthDetMetric' and 'data_root' in ds:
            assert ev.ann_file == osp.join(ds.data_root, ds.ann_file), name


@pytest.mark.slow
@pytest.mark.parametrize('path', CONFIGS, ids=osp.basename)
def test_stock_runner_and_plugin_tools_build_the_same(path, tmp_path):
    """mmengine's ``Runner.from_cfg`` on the file as it is, and the plugin's tools
    (``load_config`` + ``build_runner``), build the same model, pipelines and evaluator."""
    stock_cfg, ours_cfg = Config.fromfile(path), load_config(path)
    assert stock_cfg.to_dict() == ours_cfg.to_dict()
    runners = []
    for cfg, build, name in ((stock_cfg, Runner.from_cfg, 'stock'),
                             (ours_cfg, build_runner, 'ours')):
        cfg.work_dir = str(tmp_path / name)
        runners.append(build(cfg))
    stock, ours = runners
    assert type(stock.model) is type(ours.model)
    assert list(stock.model.state_dict()) == list(ours.model.state_dict())
    for key in ('train_dataloader', 'test_dataloader', 'test_evaluator'):
        assert stock.cfg[key] == ours.cfg[key]
