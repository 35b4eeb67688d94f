"""The study's configs are the runs the report measured: each equals the library config
with the command-line options the run was made with (model, data, schedule and hooks),
so ``tools/train.py`` on a study config trains the row's model."""
import os
import os.path as osp

import pytest
from conftest import REPO
from mmengine.config import Config

from asyncdepth_plugin.engine import load_config

STUDY = osp.join(REPO, 'projects', 'synthtown_study', 'configs')
LIB = osp.join(REPO, 'configs')
FB = 'r18-scratch_fpn_head-gn'
FCOS_LYFT = f'{FB}_1xb4-3000it_synthtown-lyft-mono3d.py'
FCOS_ITHACA = f'{FB}_1xb4-3000it_synthtown-ithaca365-mono3d.py'
LSS_ITHACA = 'r18-scratch_resnet-bev_centerhead_1xb2-3000it_synthtown-ithaca365.py'
TWO = dict(classes=['car', 'pedestrian'])
CTR = {'model.bbox_head.centerness_branch': (32, )}
KEEP12 = {'default_hooks.checkpoint.max_keep_ckpts': 12}
COMPACT = dict(depth_featurizer_type='compact', depth_channels=32)

# the Lift-Splat runs were measured before the library took the authors' pixel
# conventions and NMS per class
LSS_MEASURED = {'model.view_transform.pixel_positions': 'centres',
                'model.view_transform.depth_target_raw_bounds': False,
                'model.test_cfg.class_nms': None}

# study config -> (library config, the options of the report's command)
RUNS = {
    f'fcos3d/fcos3d_{FB}_1xb4-1600it_synthtown-lyft-2cls-mono3d.py':
        (f'fcos3d/fcos3d_{FCOS_LYFT}', dict(TWO, max_iters=1600)),
    f'asyncdepth/fcos3d-asyncdepth_{FB}_1xb4-1600it_synthtown-lyft-2cls-mono3d.py':
        (f'asyncdepth/fcos3d-asyncdepth_{FCOS_LYFT}', dict(TWO, max_iters=1600, **COMPACT)),
    f'asyncdepth/fcos3d-asyncdepth-tdrop30_{FB}_1xb4-1600it_synthtown-lyft-2cls-mono3d.py':
        (f'asyncdepth/fcos3d-asyncdepth_{FCOS_LYFT}',
         dict(TWO, max_iters=1600, **COMPACT, traversal_dropout=0.3)),
    f'asyncdepth/fcos3d-asyncdepth-tdrop15_{FB}_1xb4-1600it_synthtown-lyft-2cls-mono3d.py':
        (f'asyncdepth/fcos3d-asyncdepth_{FCOS_LYFT}',
         dict(TWO, max_iters=1600, **COMPACT, traversal_dropout=0.15)),
    f'fcos3d/fcos3d_{FB}-ctr32_1xb4-3000it_synthtown-lyft-2cls-mono3d.py':
        (f'fcos3d/fcos3d_{FCOS_LYFT}', dict(TWO, **CTR)),
    f'fcos3d/fcos3d_{FB}-ctr32_1xb4-6000it_synthtown-lyft-2cls-mono3d.py':
        (f'fcos3d/fcos3d_{FCOS_LYFT}', dict(TWO, **CTR, max_iters=6000)),
    f'fcos3d/fcos3d_{FB}-ctr32_1xb4-6000it_synthtown-ithaca365-mono3d.py':
        (f'fcos3d/fcos3d_{FCOS_ITHACA}', dict(TWO, **CTR, **KEEP12, max_iters=6000)),
    f'fcos3d/fcos3d_{FB}-ctr32-depthsup_1xb4-6000it_synthtown-ithaca365-mono3d.py':
        (f'fcos3d/fcos3d_{FCOS_ITHACA}',
         dict(TWO, **CTR, **KEEP12, max_iters=6000, depth_supervision=True)),
    f'fcos3d/fcos3d_{FB}-ctr32_1xb4-6000it_synthtown-ithaca365-minpts1-mono3d.py':
        (f'fcos3d/fcos3d_{FCOS_ITHACA}',
         dict(TWO, **CTR, **KEEP12, max_iters=6000, min_train_lidar_pts=1)),
    f'lss/lss_{LSS_ITHACA.replace("-3000it", "-2000it")}':
        (f'lss/lss_{LSS_ITHACA}', dict(
            max_iters=2000, **LSS_MEASURED,
            **{'train_dataloader.dataset.pipeline.3.rotate_first': False})),
    f'asyncdepth/lss-asyncdepth_{LSS_ITHACA.replace("-3000it", "-2000it")}':
        (f'asyncdepth/lss-asyncdepth_{LSS_ITHACA}', dict(
            max_iters=2000, **COMPACT, **LSS_MEASURED,
            **{'train_dataloader.dataset.pipeline.5.rotate_first': False},
            # run before the library's configs filtered the past points to the range
            **{f'{loader}.dataset.pipeline.{i}.point_range': None for loader, i in (
                ('train_dataloader', 8), ('val_dataloader', 4), ('test_dataloader', 4))})),
}
_LY = dict(TWO, **CTR, **COMPACT)
_IT = dict(TWO, **CTR, **KEEP12, max_iters=6000, **COMPACT)
for tag, extra in {'': {}, '-nearest': dict(past_depth_reduce='nearest'),
                   '-dc128': dict(depth_channels=128),
                   '-dc128-noiseaug': dict(depth_channels=128, train_past_noise=dict(
                       sigma_t=0.2, sigma_r=1.0, seed=None)),
                   '-dc128-syncdepth': dict(depth_channels=128, sync_depth=True),
                   '-downavg': dict(depth_featurizer_type='downsample_average'),
                   '-lite-s2d': dict(depth_featurizer_type='compact_lite_s2d'),
                   '-lite': dict(depth_featurizer_type='compact_lite'),
                   '-stride2': dict(depth_featurizer_type='compact_stride2'),
                   '-tdrop15': dict(traversal_dropout=0.15),
                   '-tdrop30': dict(traversal_dropout=0.3)}.items():
    opts = dict(_LY, **extra)
    if extra.get('depth_featurizer_type') == 'downsample_average':
        opts.pop('depth_channels')                  # Down.+Avg. has no neck to set
    RUNS[f'asyncdepth/fcos3d-asyncdepth{tag}_{FB}-ctr32_1xb4-3000it_synthtown-lyft-2cls-'
         'mono3d.py'] = (f'asyncdepth/fcos3d-asyncdepth_{FCOS_LYFT}', opts)
RUNS[f'asyncdepth/fcos3d-asyncdepth_{FB}-ctr32_1xb4-6000it_synthtown-lyft-2cls-mono3d.py'] = (
    f'asyncdepth/fcos3d-asyncdepth_{FCOS_LYFT}', dict(_LY, max_iters=6000))
for tag, extra in {'': {}, '-nearest': dict(past_depth_reduce='nearest'),
                   '-nearest@minpts1': dict(past_depth_reduce='nearest', min_train_lidar_pts=1)
                   }.items():
    tag, data = (tag.split('@')[0], '-' + tag.split('@')[1]) if '@' in tag else (tag, '')
    RUNS[f'asyncdepth/fcos3d-asyncdepth{tag}_{FB}-ctr32_1xb4-6000it_synthtown-ithaca365'
         f'{data}-mono3d.py'] = (f'asyncdepth/fcos3d-asyncdepth_{FCOS_ITHACA}', dict(_IT, **extra))
RUNS[f'asyncdepth/fcos3d-asyncdepth_{FB}-ctr32-depthsup_1xb4-6000it_synthtown-ithaca365-'
     'mono3d.py'] = (f'asyncdepth/fcos3d-asyncdepth_{FCOS_ITHACA}',
                     dict(_IT, depth_supervision=True))

# what the Runner builds from
KEYS = ('model', 'train_dataloader', 'val_dataloader', 'test_dataloader', 'val_evaluator',
        'test_evaluator', 'train_cfg', 'val_cfg', 'test_cfg', 'optim_wrapper',
        'param_scheduler', 'default_hooks', 'custom_hooks', 'randomness', 'env_cfg')


def _study_configs():
    return sorted(osp.relpath(osp.join(d, f), STUDY) for d, _, files in os.walk(STUDY)
                  for f in files if f.endswith('.py') and '_base_' not in d)


def test_every_study_config_is_a_run_listed_here():
    assert _study_configs() == sorted(RUNS)


@pytest.mark.parametrize('name', sorted(RUNS))
def test_a_study_config_is_its_run(name):
    lib, options = RUNS[name]
    ours = Config.fromfile(osp.join(STUDY, name))
    theirs = load_config(osp.join(LIB, lib), options)
    for key in KEYS:
        assert ours.to_dict().get(key) == theirs.to_dict().get(key), (name, key)


def test_each_asyncdepth_config_has_its_baseline_beside_it():
    """The pair rule of the library: the AsyncDepth config's name is its baseline's with
    ``-asyncdepth`` (a variant adds its tag after it) and the baseline exists."""
    for name in RUNS:
        if not name.startswith('asyncdepth/'):
            continue
        det, rest = osp.basename(name).split('_', 1)
        base_det = det.split('-asyncdepth')[0]
        assert osp.isfile(osp.join(STUDY, base_det, f'{base_det}_{rest}')), name


def test_every_summary_row_of_the_report_names_study_configs_that_exist():
    import re
    text = open(osp.join(REPO, 'projects', 'synthtown_study', 'report.md')).read()
    summary = text[text.index('## Summary'):text.index('## Plots')]
    rows = [line for line in summary.splitlines()
            if line.startswith('| ') and not line.startswith(('| claim', '| ---'))]
    assert len(rows) >= 10
    for row in rows:
        paths = re.findall(r'`projects/synthtown_study/configs/([^`]+\.py)`', row)
        assert paths, f'a summary row names no config: {row[:80]}'
        assert set(paths) <= set(RUNS), (row[:80], sorted(set(paths) - set(RUNS)))
