"""Every AsyncDepth config has a baseline beside it, and the two differ by the depth
branch alone: strip the AsyncDepth parts and the configs are identical."""
import glob
import os.path as osp

import pytest
from conftest import REPO
from mmengine.config import Config

from asyncdepth_plugin.apis import apply_knobs

ASYNCDEPTH_STEPS = {'LoadPastTraversals', 'PastTraversalNoise', 'AsyncDepthRenderer'}
DEPTH_KEYS = {'past_depth', 'past_mask'}
FCOS3D_PAIRS = sorted(glob.glob(osp.join(REPO, 'configs', 'asyncdepth', 'fcos3d-asyncdepth_*')))


def baseline_of(path):
    return osp.join(REPO, 'configs', 'fcos3d',
                    osp.basename(path).replace('fcos3d-asyncdepth_', 'fcos3d_'))


def strip_asyncdepth(cfg):
    d = cfg.to_dict()
    model = d['model']
    assert model.pop('type') in ('AsyncDepthFCOSMono3D', 'FCOSMono3D')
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
    assert len(FCOS3D_PAIRS) >= 4


@pytest.mark.parametrize('path', FCOS3D_PAIRS, ids=osp.basename)
def test_pair_differs_by_the_depth_branch_only(path):
    base_path = baseline_of(path)
    assert osp.isfile(base_path), f'no baseline beside {path}'
    ad, base = (apply_knobs(Config.fromfile(p)) for p in (path, base_path))
    assert ad.model.type == 'AsyncDepthFCOSMono3D' and base.model.type == 'FCOSMono3D'
    assert any(t['type'] == 'AsyncDepthRenderer' for t in ad.train_dataloader.dataset.pipeline)
    assert not any(t['type'] in ASYNCDEPTH_STEPS
                   for t in base.train_dataloader.dataset.pipeline)
    a, b = strip_asyncdepth(ad), strip_asyncdepth(base)
    differing = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
    assert differing == [], f'{osp.basename(path)} and its baseline differ in {differing}'
