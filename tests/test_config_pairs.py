"""Every AsyncDepth config has a baseline beside it, and the two differ by the depth
branch alone: strip the AsyncDepth parts and the configs are identical."""
import glob
import os.path as osp

import pytest
from conftest import REPO
from mmengine.config import Config

from asyncdepth_plugin.engine import apply_knobs

ASYNCDEPTH_STEPS = {'LoadPastTraversals', 'PastTraversalNoise', 'AsyncDepthRenderer'}
DEPTH_KEYS = {'past_depth', 'past_mask'}
# detector prefix -> (baseline model type, AsyncDepth model type)
DETECTORS = {'fcos3d': ('FCOSMono3D', 'AsyncDepthFCOSMono3D'),
             'lss': ('LSSDetector', 'AsyncDepthLSSDetector')}
PAIRS = sorted(p for det in DETECTORS for p in glob.glob(
    osp.join(REPO, 'configs', 'asyncdepth', f'{det}-asyncdepth_*')))


def detector_of(path):
    return osp.basename(path).split('-asyncdepth_')[0]


def baseline_of(path):
    det = detector_of(path)
    return osp.join(REPO, 'configs', det,
                    osp.basename(path).replace(f'{det}-asyncdepth_', f'{det}_'))


def strip_asyncdepth(cfg):
    d = cfg.to_dict()
    model = d['model']
    assert model.pop('type') in {t for pair in DETECTORS.values() for t in pair}
    model.pop('depth_featurizer', None)
    model.pop('fusion', None)
    for loader in ('train_dataloader', 'val_dataloader', 'test_dataloader'):
        ds = d[loader]['dataset']
        steps = [dict(t) for t in ds['pipeline'] if t['type'] not in ASYNCDEPTH_STEPS]
        for t in steps:
            if 'keys' in t:
                t['keys'] = [k for k in t['keys'] if k not in DEPTH_KEYS]
        ds['pipeline'] = steps
    return d


def test_there_are_pairs():
    assert sum(detector_of(p) == 'fcos3d' for p in PAIRS) >= 4
    assert sum(detector_of(p) == 'lss' for p in PAIRS) >= 4


@pytest.mark.parametrize('path', PAIRS, ids=osp.basename)
def test_pair_differs_by_the_depth_branch_only(path):
    base_path = baseline_of(path)
    assert osp.isfile(base_path), f'no baseline beside {path}'
    ad, base = (apply_knobs(Config.fromfile(p)) for p in (path, base_path))
    base_type, ad_type = DETECTORS[detector_of(path)]
    assert ad.model.type == ad_type and base.model.type == base_type
    assert any(t['type'] == 'AsyncDepthRenderer' for t in ad.train_dataloader.dataset.pipeline)
    assert not any(t['type'] in ASYNCDEPTH_STEPS
                   for t in base.train_dataloader.dataset.pipeline)
    a, b = strip_asyncdepth(ad), strip_asyncdepth(base)
    differing = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
    assert differing == [], f'{osp.basename(path)} and its baseline differ in {differing}'
