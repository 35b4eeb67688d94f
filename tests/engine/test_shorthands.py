"""Every command-line shorthand, given as --cfg-options would give it, reaches what is
built, and gives the same config as its values written at their full paths."""
import argparse
import copy
import os.path as osp

import pytest
import torch
from conftest import REPO
from mmcv.transforms import Compose
from mmdet3d.registry import DATASETS, METRICS, MODELS
from mmengine.config import Config, DictAction
from mmengine.registry import init_default_scope
from mmengine.runner import Runner

from asyncdepth_plugin.engine import SHORTHANDS, expand_shorthands, load_config
from asyncdepth_plugin.engine.config_variables import follow_edited_copies
from asyncdepth_plugin.engine.option_keys import RUNNER_KEYS

NAME = 'r18-scratch_fpn_head-gn_1xb4-3000it_synthtown-lyft-mono3d.py'
BASELINE = osp.join(REPO, 'configs', 'fcos3d', 'fcos3d_' + NAME)
ASYNCDEPTH = osp.join(REPO, 'configs', 'asyncdepth', 'fcos3d-asyncdepth_' + NAME)


def parse(*options):
    """``--cfg-options OPTIONS`` as tools/train.py parses them."""
    parser = argparse.ArgumentParser()
    parser.add_argument('--cfg-options', nargs='+', action=DictAction)
    return parser.parse_args(['--cfg-options', *options]).cfg_options if options else None


def load(path, *options):
    """The config as tools/train.py sees it after ``--cfg-options OPTIONS``."""
    return load_config(path, parse(*options))


def transforms(cfg, loader, type_name):
    init_default_scope('mmdet3d')
    pipeline = Compose(cfg[loader].dataset.pipeline)
    return [t for t in pipeline.transforms if type(t).__name__ == type_name]


def test_num_traversals_train_and_test_including_zero():
    cfg = load(ASYNCDEPTH, 'num_traversals=2')
    assert [t.num_traversals for t in transforms(cfg, 'train_dataloader',
                                                 'LoadPastTraversals')] == [2]
    assert [t.num_traversals for t in transforms(cfg, 'test_dataloader',
                                                 'LoadPastTraversals')] == [2]
    assert transforms(cfg, 'train_dataloader', 'LoadPastTraversals')[0].select == 'random'
    cfg = load(ASYNCDEPTH, 'test_num_traversals=0')
    assert transforms(cfg, 'train_dataloader', 'LoadPastTraversals')[0].num_traversals == 5
    load0 = transforms(cfg, 'test_dataloader', 'LoadPastTraversals')[0]
    assert load0.num_traversals == 0
    out = load0.transform(dict(past_traversals=[dict(frames=['never-read'])],
                               traversal_store=None, lidar2global=torch.eye(4).numpy()))
    assert out['past_mask'].tolist() == [False] and len(out['past_points'][0]) == 0
    assert transforms(cfg, 'val_dataloader', 'LoadPastTraversals')[0].num_traversals == 0


def test_traversal_dropout_reaches_the_training_loader_only():
    cfg = load(ASYNCDEPTH, 'traversal_dropout=0.3')
    assert [t.traversal_dropout for t in transforms(cfg, 'train_dataloader',
                                                    'LoadPastTraversals')] == [0.3]
    assert [t.traversal_dropout for t in transforms(cfg, 'test_dataloader',
                                                    'LoadPastTraversals')] == [0.0]
    for bad in ('1.0', '-0.1', 'lots', 'True'):
        with pytest.raises(ValueError, match='traversal_dropout must be a number'):
            load(ASYNCDEPTH, f'traversal_dropout={bad}')
    with pytest.raises(KeyError, match='traversal_dropout'):    # no branch to act on
        load(BASELINE, 'traversal_dropout=0.3')


def test_data_root_and_info_files_reach_datasets_and_evaluators(prepared_lyft, tmp_path):
    raw, out, _ = prepared_lyft
    # another layout than the configs': DATA/world/v1.01-train and DATA/prepared/*.pkl
    data = tmp_path / 'data'
    data.mkdir()
    (data / 'world').symlink_to(raw)
    (data / 'prepared').symlink_to(out)
    cfg = load(ASYNCDEPTH, f'data_root={data}/', 'train_ann_file=prepared/lyft_infos_train.pkl',
               'test_ann_file=prepared/lyft_infos_test.pkl', 'raw_prefix=world/v1.01-train')
    train = DATASETS.build(cfg.train_dataloader.dataset)
    test = DATASETS.build(cfg.test_dataloader.dataset)
    assert train.ann_file == osp.join(f'{data}/', 'prepared/lyft_infos_train.pkl')
    assert len(train) > 0 and len(test) > 0
    assert test[0]['inputs']['img'].shape[0] == 3           # images found under data_root
    for name in ('val_evaluator', 'test_evaluator'):
        metric = METRICS.build(cfg[name])
        assert metric.ann_file == test.ann_file


# the CPU configs: image FPN 64 wide, depth branch 32 (the paper's 2 : 1)
@pytest.mark.parametrize('kind,cls,width', [('learned', 'DepthFeaturizer', 96),
                                            ('downsample_average', 'DownsampleAverage', 65),
                                            ('compact', 'CompactDepthFeaturizer', 96),
                                            ('compact_stride2', 'CompactDepthFeaturizer',
                                             96),
                                            ('compact_lite', 'CompactDepthFeaturizer', 96),
                                            ('compact_lite_s2d', 'CompactDepthFeaturizer',
                                             96)])
def test_featurizer_type_and_the_widths_follow(kind, cls, width):
    model = MODELS.build(load(ASYNCDEPTH, f'depth_featurizer_type={kind}').model)
    assert type(model.depth_featurizer).__name__ == cls
    assert model.bbox_head.cls_convs[0].conv.in_channels == width
    feats = model.extract_feat(dict(imgs=torch.rand(1, 3, 64, 96),
                                    past_depth=torch.full((1, 5, 64, 96), 20.0),
                                    past_mask=torch.ones(1, 5, dtype=torch.bool)))
    assert feats[0].shape[1] == width
    with pytest.raises(KeyError, match='depth_featurizers'):
        load(ASYNCDEPTH, 'depth_featurizer_type=resnet50')
    wrong = load(ASYNCDEPTH, f'depth_featurizer_type={kind}', 'model.bbox_head.in_channels=300')
    with pytest.raises(ValueError, match=f'fused features have {width} channels'):
        MODELS.build(wrong.model)


@pytest.mark.parametrize('kind', ['learned', 'compact', 'compact_stride2',
                                  'compact_lite', 'compact_lite_s2d'])
def test_depth_channels_sets_the_branch_width_and_the_head_follows(kind):
    model = MODELS.build(load(ASYNCDEPTH, f'depth_featurizer_type={kind}',
                              'depth_channels=128').model)
    assert model.depth_featurizer.out_channels == 128
    assert model.bbox_head.cls_convs[0].conv.in_channels == 64 + 128
    feats = model.extract_feat(dict(imgs=torch.rand(1, 3, 64, 96),
                                    past_depth=torch.full((1, 5, 64, 96), 20.0),
                                    past_mask=torch.ones(1, 5, dtype=torch.bool)))
    assert [f.shape[1] for f in feats] == [192] * 5
    # the entry in the config is not edited: another build without the shorthand has the CPU
    # configs' width (half the image FPN's 64)
    assert MODELS.build(load(ASYNCDEPTH, f'depth_featurizer_type={kind}').model
                        ).depth_featurizer.out_channels == 32
    with pytest.raises(KeyError, match='has no neck'):
        load(ASYNCDEPTH, 'depth_featurizer_type=downsample_average', 'depth_channels=32')


def test_pooling_and_featurizer_init(tmp_path):
    model = MODELS.build(load(ASYNCDEPTH, 'depth_pool=max').model)
    assert model.depth_featurizer.pool == 'max'
    # a local checkpoint for the depth backbone: its weights are loaded by init_weights
    src = MODELS.build(load(ASYNCDEPTH).model.depth_featurizer).backbone
    ckpt = tmp_path / 'depth_r18.pth'
    torch.save(dict(state_dict=src.state_dict()), ckpt)
    model = MODELS.build(load(ASYNCDEPTH, f'depth_featurizer_init={ckpt}').model)
    model.init_weights()
    torch.testing.assert_close(model.depth_featurizer.backbone.layer1[0].conv1.weight,
                               src.layer1[0].conv1.weight)
    with pytest.raises(FileNotFoundError, match='local file'):
        load(ASYNCDEPTH, f'depth_featurizer_init={tmp_path}/missing.pth')


def test_noise_and_sync_depth():
    cfg = load(ASYNCDEPTH, 'past_noise.sigma_t=0.2', 'past_noise.sigma_r=1.0',
               'past_noise.seed=7', 'train_past_noise.sigma_t=0.1')
    test_noise = transforms(cfg, 'test_dataloader', 'PastTraversalNoise')[0]
    assert (test_noise.sigma_t, test_noise.sigma_r, test_noise.seed) == (0.2, 1.0, 7)
    train_noise = transforms(cfg, 'train_dataloader', 'PastTraversalNoise')[0]
    assert (train_noise.sigma_t, train_noise.sigma_r) == (0.1, 0.0)
    cfg = load(ASYNCDEPTH, 'sync_depth=True')
    for loader in ('train_dataloader', 'test_dataloader'):
        assert transforms(cfg, loader, 'AsyncDepthRenderer')[0].sync is True
    cfg = load(ASYNCDEPTH, 'past_depth_reduce=nearest')
    for loader in ('train_dataloader', 'test_dataloader'):
        assert transforms(cfg, loader, 'AsyncDepthRenderer')[0].reduce == 'nearest'
    # as the depth-branch shorthands of the model: nothing to change on a baseline (study options)
    for rule in ('farthest', 'nearest'):
        cfg = load(BASELINE, f'past_depth_reduce={rule}')
        assert cfg.train_dataloader == load(BASELINE).train_dataloader
        assert cfg.test_dataloader == load(BASELINE).test_dataloader
    with pytest.raises(ValueError, match='past_depth_reduce'):
        load(ASYNCDEPTH, 'past_depth_reduce=mean')
    # the baseline has no depth branch: noise there is an error, not a silent no-op
    with pytest.raises(KeyError, match='PastTraversalNoise'):
        load(BASELINE, 'past_noise.sigma_t=0.2')
    with pytest.raises(KeyError, match='AsyncDepthRenderer'):
        load(BASELINE, 'sync_depth=True')
    assert load(BASELINE).model.type == 'FCOSMono3D'          # the defaults are no-ops there


def test_classes_reach_datasets_and_head(lyft_data_root):
    init_default_scope('mmdet3d')               # the dataset's pipeline is built below
    cfg = load(BASELINE, f'data_root={lyft_data_root}', 'classes=[car,pedestrian]')
    assert MODELS.build(cfg.model).bbox_head.num_classes == 2
    train = DATASETS.build(cfg.train_dataloader.dataset)
    labels = {int(x) for i in range(0, len(train), 7)
              for x in train.get_data_info(i)['ann_info']['gt_labels_3d']}
    assert labels == {0, 1}                                  # trucks etc. dropped
    assert DATASETS.build(cfg.test_dataloader.dataset).metainfo['classes'] == (
        'car', 'pedestrian')


def test_max_iters_moves_the_schedule():
    cfg = load(BASELINE, 'max_iters=800')
    assert cfg.train_cfg.max_iters == 800 and cfg.train_cfg.val_interval == 800
    cosine = [s for s in cfg.param_scheduler if s.type == 'CosineAnnealingLR'][0]
    assert cosine.end == 800 and cosine.T_max == 800


def test_the_stock_runner_runs_the_expanded_config(lyft_data_root, tmp_path):
    """The shorthands are expanded before the stock Runner is built, and the config dumped
    into the work dir is the one that ran."""
    cfg = load_config(ASYNCDEPTH, {'data_root': lyft_data_root, 'num_traversals': 3,
                                   'max_iters': 1})
    cfg.work_dir = str(tmp_path / 'work')
    runner = Runner.from_cfg(cfg)
    assert type(runner) is Runner
    loader = runner.build_dataloader(runner.cfg.train_dataloader)
    batch = next(iter(loader))
    assert batch['inputs']['past_depth'][0].shape[0] == 3
    dumped = Config.fromfile(osp.join(runner.work_dir, osp.basename(ASYNCDEPTH)))
    assert dumped.train_dataloader.dataset.pipeline[2].num_traversals == 3
    assert dumped.train_dataloader.dataset.data_root == lyft_data_root


def test_min_train_lidar_pts_reaches_the_training_dataset_only():
    cfg = load(ASYNCDEPTH, 'min_train_lidar_pts=1')
    assert cfg.train_dataloader.dataset.min_lidar_pts == 1
    assert 'min_lidar_pts' not in cfg.test_dataloader.dataset
    assert 'min_lidar_pts' not in load(ASYNCDEPTH).train_dataloader.dataset
    cfg = Config.fromfile(BASELINE)
    cfg.train_dataloader.dataset.type = 'NuScenesDataset'       # has no such argument
    with pytest.raises(KeyError, match='NuScenesDataset'):
        expand_shorthands(cfg, dict(min_train_lidar_pts=1))


def test_a_typo_on_the_command_line_is_refused_with_the_closest_name():
    with pytest.raises(KeyError, match="did you mean 'test_num_traversals'"):
        load(ASYNCDEPTH, 'test_num_traversal=0')
    with pytest.raises(KeyError, match="did you mean 'train_dataloader'"):
        load(ASYNCDEPTH, 'train_dataloder.batch_size=2')
    assert load(ASYNCDEPTH, 'train_dataloader.batch_size=3').train_dataloader.batch_size == 3


def _steps(cfg, loader, type_name):
    """Indices of the ``type_name`` steps of a dataloader's pipeline."""
    return [i for i, t in enumerate(cfg[loader].dataset.pipeline) if t.type == type_name]


def _at_full_paths(path, write):
    """The config with values written at their full paths by ``write(cfg, at)``, where
    ``at(loader, type_name)`` is the list of pipeline-step paths of that type."""
    cfg = Config.fromfile(path)
    options = {}

    def at(loader, type_name):
        return [f'{loader}.dataset.pipeline.{i}' for i in _steps(cfg, loader, type_name)]

    write(options, at)
    written = copy.deepcopy(cfg)
    cfg.merge_from_dict(options, allow_list_keys=True)
    # as the tools merge them: the variables whose copies were edited follow
    follow_edited_copies(written, cfg, list(options), RUNNER_KEYS)
    return cfg


LOADERS = ('train_dataloader', 'val_dataloader', 'test_dataloader')
EQUIVALENT = {
    'num_traversals=2': lambda o, at: o.update(
        {'num_traversals': 2, **{f'{p}.num_traversals': 2 for loader in LOADERS
                                 for p in at(loader, 'LoadPastTraversals')}}),
    'test_num_traversals=1': lambda o, at: o.update(
        {f'{p}.num_traversals': 1 for loader in LOADERS[1:]
         for p in at(loader, 'LoadPastTraversals')}),
    'traversal_dropout=0.25': lambda o, at: o.update(
        {f'{p}.traversal_dropout': 0.25 for p in at('train_dataloader', 'LoadPastTraversals')}),
    'past_noise.sigma_t=0.2': lambda o, at: o.update(
        {f'{p}.{k}': v for loader in LOADERS[1:] for p in at(loader, 'PastTraversalNoise')
         for k, v in dict(sigma_t=0.2).items()}),
    'sync_depth=True': lambda o, at: o.update(
        {f'{p}.sync': True for loader in LOADERS for p in at(loader, 'AsyncDepthRenderer')}),
    'past_depth_reduce=nearest': lambda o, at: o.update(
        {f'{p}.reduce': 'nearest' for loader in LOADERS
         for p in at(loader, 'AsyncDepthRenderer')}),
    'data_root=/elsewhere/': lambda o, at: o.update(
        {**{f'{loader}.dataset.data_root': '/elsewhere/' for loader in LOADERS},
         'data_root': '/elsewhere/',
         'test_evaluator.ann_file': '/elsewhere/synthtown-lyft-resplit/lyft_infos_test.pkl',
         'val_evaluator.ann_file': '/elsewhere/synthtown-lyft-resplit/lyft_infos_test.pkl'}),
    'max_iters=800': lambda o, at: o.update(
        {'max_iters': 800, 'train_cfg.max_iters': 800, 'train_cfg.val_interval': 800,
         'param_scheduler.1.end': 800, 'param_scheduler.1.T_max': 800}),
    'depth_channels=128': lambda o, at: o.update(
        {'depth_channels': 128, 'model.depth_featurizer.neck.out_channels': 128}),
    'depth_pool=max': lambda o, at: o.update({'model.depth_featurizer.pool': 'max'}),
    'min_train_lidar_pts=1': lambda o, at: o.update(
        {'train_dataloader.dataset.min_lidar_pts': 1}),
    'classes=[car,pedestrian]': lambda o, at: o.update(
        {'classes': ['car', 'pedestrian'], 'model.bbox_head.num_classes': 2,
         **{f'{loader}.dataset.metainfo.classes': ('car', 'pedestrian')
            for loader in LOADERS}}),
}


@pytest.mark.parametrize('option', sorted(EQUIVALENT))
def test_a_shorthand_gives_the_config_of_its_full_paths(option, tmp_path):
    """The dumped config of a shorthand equals the one with its values written at their
    full paths (so a shorthand is only a short way to write them)."""
    short = load(ASYNCDEPTH, option)
    full = _at_full_paths(ASYNCDEPTH, EQUIVALENT[option])
    assert short.to_dict() == full.to_dict()
    short.dump(str(tmp_path / 'short.py'))
    full.dump(str(tmp_path / 'full.py'))
    assert (tmp_path / 'short.py').read_text() == (tmp_path / 'full.py').read_text()
    assert short.to_dict() != Config.fromfile(ASYNCDEPTH).to_dict()     # it did change


def test_every_shorthand_is_listed_with_what_it_sets():
    """The table of shorthands (the docs list it) names every one the tools accept."""
    doc = open(osp.join(REPO, 'docs', 'experiments.md')).read()
    missing = [k for k in SHORTHANDS if f'`{k}`' not in doc]
    assert not missing, f'shorthands missing from docs/experiments.md: {missing}'

