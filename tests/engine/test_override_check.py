"""An override of a config variable given to mmdet3d's own tools (which do not expand the
plugin's shorthands) stops the run, naming the key and its full paths; expanded overrides
(the plugin's tools) and full-path overrides run."""
import os.path as osp

import mmdet3d
import pytest
from conftest import REPO, run_python
from mmengine.config import Config

from asyncdepth_plugin.engine import load_config
from asyncdepth_plugin.engine.override_check import dropped_overrides, format_dropped

ASYNCDEPTH = osp.join(REPO, 'configs', 'asyncdepth', 'fcos3d-asyncdepth_r18-scratch_fpn_head-'
                      'gn_1xb4-3000it_synthtown-lyft-mono3d.py')
MMDET3D_TRAIN = osp.join(osp.dirname(mmdet3d.__file__), '.mim', 'tools', 'train.py')


def _merged(path, options):
    """The config as mmdet3d's tools/train.py makes it: read, then options merged."""
    cfg = Config.fromfile(path)
    cfg.merge_from_dict(options)
    return cfg


def test_a_variable_changed_alone_is_named_with_its_full_paths():
    dropped = dropped_overrides(_merged(ASYNCDEPTH, {'num_traversals': 1}))
    assert [(k, v) for k, v, _ in dropped] == [('num_traversals', 1)]
    paths = dropped[0][2]
    assert paths and all(p.endswith('.num_traversals') and v == 1 for p, v in paths.items())
    assert any(p.startswith('train_dataloader.dataset.pipeline.') for p in paths)
    assert any(p.startswith('test_dataloader.dataset.pipeline.') for p in paths)
    text = format_dropped(dropped, ASYNCDEPTH)
    assert 'num_traversals' in text and 'tools/train.py' in text
    assert next(iter(paths)) in text
    for key, value in (('max_iters', 8), ('data_root', '/elsewhere/'),
                       ('classes', ['car', 'pedestrian'])):
        assert [k for k, _, _ in dropped_overrides(_merged(ASYNCDEPTH, {key: value}))] == [key]


def test_a_shorthand_that_is_no_variable_of_the_file_is_named_too():
    """mmdet3d's train.py adds such a key at the top, where nothing reads it."""
    for key, value, field in (('test_num_traversals', 0, 'num_traversals'),
                              ('traversal_dropout', 0.3, 'traversal_dropout'),
                              ('depth_pool', 'max', 'pool')):
        cfg = _merged(ASYNCDEPTH, {key: value})
        assert key not in Config.fromfile(ASYNCDEPTH)
        dropped = dropped_overrides(cfg)
        assert [k for k, _, _ in dropped] == [key], key
        assert all(p.endswith('.' + field) for p in dropped[0][2]), dropped
        # the plugin's tools expand it: nothing dropped
        assert dropped_overrides(load_config(ASYNCDEPTH, {key: value})) == []
    # the same value the config already has: nothing to refuse
    assert dropped_overrides(_merged(ASYNCDEPTH, {'depth_pool': 'mean'})) == []


def test_expanded_full_path_and_unchanged_overrides_pass():
    assert dropped_overrides(Config.fromfile(ASYNCDEPTH)) == []
    assert dropped_overrides(load_config(ASYNCDEPTH, {'num_traversals': 1, 'max_iters': 8,
                                                      'classes': ['car']})) == []
    cfg = Config.fromfile(ASYNCDEPTH)
    step = next(i for i, t in enumerate(cfg.train_dataloader.dataset.pipeline)
                if t.type == 'LoadPastTraversals')
    full = _merged(ASYNCDEPTH, {f'train_dataloader.dataset.pipeline.{step}.num_traversals': 2,
                                'train_cfg.max_iters': 7})
    assert dropped_overrides(full) == []
    assert dropped_overrides(_merged(ASYNCDEPTH, {'num_traversals': 5})) == []   # same value


def _full_path_data(cfg, data_root):
    """``data_root`` at every path it stands for, as a user of mmdet3d's tools writes it."""
    options = {f'{loader}.dataset.data_root': data_root
               for loader in ('train_dataloader', 'val_dataloader', 'test_dataloader')}
    for ev in ('val_evaluator', 'test_evaluator'):
        options[f'{ev}.ann_file'] = cfg[ev].ann_file.replace(cfg.data_root, data_root, 1)
    return options


@pytest.mark.slow
def test_mmdet3d_train_py_refuses_a_dropped_override_and_runs_a_full_path_one(
        lyft_data_root, tmp_path):
    base = _full_path_data(Config.fromfile(ASYNCDEPTH), lyft_data_root)
    common = [f'{k}={v}' for k, v in base.items()] + [
        'train_cfg.max_iters=1', 'train_cfg.val_interval=10', 'train_dataloader.batch_size=1',
        'train_dataloader.num_workers=0', 'train_dataloader.persistent_workers=False']
    work = tmp_path / 'refused'
    proc = run_python([MMDET3D_TRAIN, ASYNCDEPTH, '--work-dir', str(work), '--cfg-options',
                       *common, 'num_traversals=1'], timeout=600, check=False)
    assert proc.returncode != 0
    err = proc.stderr + proc.stdout
    assert 'OverrideCheckHook' in err and "'num_traversals'" in err
    assert 'train_dataloader.dataset.pipeline.' in err and 'tools/train.py' in err
    assert not (work / 'iter_1.pth').exists()
    work = tmp_path / 'full'
    run_python([MMDET3D_TRAIN, ASYNCDEPTH, '--work-dir', str(work), '--cfg-options', *common],
               timeout=600)
    assert (work / 'iter_1.pth').is_file()
