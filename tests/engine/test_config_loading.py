"""``--cfg-options`` as the tools load them: a value that cannot be parsed names its key,
a shorthand and a full path it stands for given with different values are refused naming
both, and the dumped config's top-level variables show the values that ran."""
import os.path as osp

import pytest
from conftest import REPO
from mmengine.config import Config

from asyncdepth_plugin.engine import load_config

ASYNCDEPTH = osp.join(REPO, 'configs', 'asyncdepth', 'fcos3d-asyncdepth_r18-scratch_fpn_'
                      'head-gn_1xb4-3000it_synthtown-lyft-mono3d.py')


@pytest.mark.parametrize('options,key', [
    (dict(num_traversals='abc'), 'num_traversals'),
    (dict(num_traversals=2.5), 'num_traversals'),
    (dict(test_num_traversals=-1), 'test_num_traversals'),
    (dict(max_iters='many'), 'max_iters'),
    (dict(depth_channels='wide'), 'depth_channels'),
    (dict(sync_depth='yes'), 'sync_depth'),
    (dict(past_noise='big'), 'past_noise'),
    ({'train_dataloader.batch_size': 'abc'}, 'train_dataloader.batch_size'),
    ({'model.depth_featurizer.pool': 3, 'randomness.seed': 'x'}, 'randomness.seed'),
])
def test_a_value_that_cannot_be_parsed_names_its_key(options, key):
    with pytest.raises(ValueError, match=rf'--cfg-options {key}='):
        load_config(ASYNCDEPTH, options)


def test_a_shorthand_and_its_full_path_with_different_values_are_refused_naming_both():
    with pytest.raises(ValueError, match=r"max_iters=8 and train_cfg\.max_iters=5 set "
                                         r"train_cfg\.max_iters to different values"):
        load_config(ASYNCDEPTH, {'max_iters': 8, 'train_cfg.max_iters': 5})
    with pytest.raises(ValueError, match=r'num_traversals=2 and train_dataloader\.dataset\.'
                                         r'pipeline\.2\.num_traversals=4'):
        load_config(ASYNCDEPTH, {'num_traversals': 2,
                                 'train_dataloader.dataset.pipeline.2.num_traversals': 4})
    # the same value twice, or a full path the shorthand does not set, is accepted
    cfg = load_config(ASYNCDEPTH, {'max_iters': 8, 'train_cfg.max_iters': 8,
                                   'train_dataloader.batch_size': 2})
    assert cfg.train_cfg.max_iters == 8 and cfg.train_dataloader.batch_size == 2


def test_the_dumped_config_shows_the_values_that_ran(tmp_path):
    def dumped(options):
        cfg = load_config(ASYNCDEPTH, options)
        cfg.dump(str(tmp_path / 'dumped.py'))
        return Config.fromfile(str(tmp_path / 'dumped.py'))

    cfg = dumped(dict(num_traversals=9))
    ran = [t.num_traversals for name in ('train_dataloader', 'val_dataloader', 'test_dataloader')
           for t in cfg[name].dataset.pipeline if t.type == 'LoadPastTraversals']
    assert ran == [9, 9, 9]
    # the top-level variables the loaders' pipelines were made of say the same
    assert cfg.num_traversals == 9
    assert cfg.past_train[0].num_traversals == 9 and cfg.past_test[0].num_traversals == 9
    # a full path edits the copy of one variable: that one follows, the other stays
    cfg = dumped({'train_dataloader.dataset.pipeline.2.num_traversals': 3})
    assert cfg.past_train[0].num_traversals == 3 and cfg.past_test[0].num_traversals == 5
    # a copy replaced whole (another featurizer type) leaves the table's entries alone
    cfg = dumped(dict(depth_featurizer_type='compact'))
    assert cfg.model.depth_featurizer.type == 'CompactDepthFeaturizer'
    assert cfg.depth_featurizers.learned.type == 'DepthFeaturizer'
    assert cfg.depth_backbone.in_channels == 1
