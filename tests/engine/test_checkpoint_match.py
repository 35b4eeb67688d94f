"""A checkpoint of the other model (baseline vs AsyncDepth) is refused before anything runs,
naming the groups of missing and unexpected weights; a warm start on purpose is allowed
with ``allow_partial_checkpoint=True`` and logs what starts from random init."""
import os.path as osp
import re

import pytest
import torch
from conftest import REPO
from mmdet3d.registry import MODELS
from mmengine.config import Config
from mmengine.registry import init_default_scope
from mmengine.runner import Runner

from asyncdepth_plugin.engine import CheckpointMismatchError, launch, load_config
from asyncdepth_plugin.engine.checkpoint_match import group_keys

NAME = 'r18-scratch_fpn_head-gn_1xb4-3000it_synthtown-lyft-mono3d.py'
BASELINE = osp.join(REPO, 'configs', 'fcos3d', 'fcos3d_' + NAME)
ASYNCDEPTH = osp.join(REPO, 'configs', 'asyncdepth', 'fcos3d-asyncdepth_' + NAME)


@pytest.fixture(scope='module')
def checkpoints(tmp_path_factory):
    """A checkpoint (state dict as mmengine saves it) of each model."""
    init_default_scope('mmdet3d')
    out = {}
    for name, path in (('baseline', BASELINE), ('asyncdepth', ASYNCDEPTH)):
        model = MODELS.build(Config.fromfile(path).model)
        file = str(tmp_path_factory.mktemp('ckpt') / f'{name}.pth')
        torch.save(dict(meta=dict(iter=1), state_dict=model.state_dict()), file)
        out[name] = file
    return out


@pytest.mark.parametrize('config,ckpt,group,widths', [
    (ASYNCDEPTH, 'baseline', r'missing in the checkpoint \(would start from random init\): '
     r'depth_featurizer\.\* \(\d+ keys\)', ('64, 64', '64, 96')),
    (BASELINE, 'asyncdepth', r'in the checkpoint but not in the model \(would be '
     r'dropped\): depth_featurizer\.\* \(\d+ keys\)', ('64, 96', '64, 64'))])
def test_testing_with_the_other_models_checkpoint_is_refused(checkpoints, lyft_data_root,
                                                             tmp_path, config, ckpt, group,
                                                             widths):
    with pytest.raises(CheckpointMismatchError) as err:
        launch.test_main([config, checkpoints[ckpt], '--work-dir', str(tmp_path),
                   '--cfg-options', f'data_root={lyft_data_root}',
                   'test_dataloader.num_workers=0', 'test_dataloader.persistent_workers=False'])
    msg = str(err.value)
    assert checkpoints[ckpt] in msg and 'allow_partial_checkpoint=True' in msg
    assert re.search(group, msg), msg
    # the head's first convolutions, widened by the depth branch (64 -> 96 inputs)
    for conv in ('cls_convs', 'reg_convs'):
        assert (f'bbox_head.{conv}.0.conv.weight: checkpoint ({widths[0]}, 3, 3), model '
                f'({widths[1]}, 3, 3)') in msg, msg
    assert not list(tmp_path.glob('*/asyncdepth_eval'))           # nothing evaluated


def test_a_warm_start_on_purpose_loads_and_logs_what_starts_random(checkpoints,
                                                                   lyft_data_root, tmp_path):
    cfg = load_config(ASYNCDEPTH, dict(data_root=lyft_data_root,
                                       allow_partial_checkpoint=True))
    cfg.work_dir = str(tmp_path)
    cfg.load_from = checkpoints['baseline']
    runner = Runner.from_cfg(cfg)
    baseline = torch.load(checkpoints['baseline'], weights_only=False)['state_dict']
    random_depth = runner.model.depth_featurizer.state_dict()
    runner.load_checkpoint(checkpoints['baseline'])
    sd = runner.model.state_dict()
    assert torch.equal(sd['backbone.conv1.weight'], baseline['backbone.conv1.weight'])
    assert all(torch.equal(v, random_depth[k])
               for k, v in runner.model.depth_featurizer.state_dict().items())
    log = open(runner.logger.handlers[-1].baseFilename).read() \
        if hasattr(runner.logger.handlers[-1], 'baseFilename') else ''
    assert 'Loading ' + checkpoints['baseline'] + ' partially' in log
    assert 'depth_featurizer.*' in log


def test_keys_are_grouped_by_the_widest_prefix_they_fill():
    universe = ['a.x.w', 'a.x.b', 'a.y.w', 'b.w', 'c.z.w', 'c.z.b']
    assert group_keys(['a.x.w', 'a.x.b', 'a.y.w', 'c.z.w'], universe) == [
        'a.* (3 keys)', 'c.z.w']
    assert group_keys(['a.x.w', 'a.x.b', 'b.w'], universe) == ['a.x.* (2 keys)', 'b.w']
