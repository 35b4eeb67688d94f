"""The paper-setting configs load, keep the stock model, and build."""
import os.path as osp

import pytest
import torch
from conftest import REPO
from mmdet3d.registry import MODELS
from mmengine.config import Config

PAPER = {
    'lyft': 'fcos3d-asyncdepth_r101-caffe-dcn_fpn_head-gn_4xb4-20e_lyft-resplit-mono3d.py',
    'ithaca365': 'fcos3d-asyncdepth_r101-caffe-dcn_fpn_head-gn_4xb4-20e_ithaca365-mono3d.py',
}


@pytest.mark.parametrize('name', sorted(PAPER))
def test_paper_config(name):
    cfg = Config.fromfile(osp.join(REPO, 'configs', 'asyncdepth', PAPER[name]))
    m = cfg.model
    assert m.type == 'AsyncDepthFCOSMono3D'
    assert m.backbone.depth == 101 and m.backbone.dcn.type == 'DCNv2'
    assert m.backbone.stage_with_dcn == (False, False, True, True)
    assert m.bbox_head.bbox_code_size == 7 and m.bbox_head.dcn_on_last_conv
    assert m.backbone.frozen_stages == 1 and m.backbone.norm_eval   # the pretrained setting
    assert m.depth_featurizer.backbone.norm_eval and m.depth_featurizer.get(
        'depth_encoding', 'raw') == 'raw'                                # the authors' input
    assert m.train_cfg.code_weight == [1.0, 1.0, 0.2, 1.0, 1.0, 1.0, 1.0]
    assert cfg.optim_wrapper.optimizer.lr == 0.002 and cfg.train_cfg.max_epochs == 20
    assert cfg.param_scheduler[1].milestones == [10, 15]
    assert cfg.train_dataloader.batch_size == 4 and '_4xb4-' in PAPER[name]  # paper: 4 x 4
    classes = ('car', 'pedestrian') if name == 'ithaca365' else (
        'car', 'truck', 'bus', 'bicycle', 'pedestrian')
    assert m.bbox_head.num_classes == len(classes)
    assert tuple(cfg.train_dataloader.dataset.metainfo.classes) == classes
    if name == 'ithaca365':
        assert cfg.test_evaluator.visible_camera == 'cam0'
        assert cfg.test_evaluator.only_accurate_localization
        assert cfg.test_dataloader.dataset.type == 'Ithaca365Dataset'
    model = MODELS.build(m)
    assert type(model).__name__ == 'AsyncDepthFCOSMono3D'
    assert model.depth_featurizer.backbone.conv1.in_channels == 1
    assert model.bbox_head.cls_convs[0].conv.in_channels == 384           # 256 + 128


LSS = {'lyft': 'lss_swin-t_resnet-bev_centerhead_4xb2-20e_lyft-resplit.py',
       'ithaca365': 'lss_swin-t_resnet-bev_centerhead_4xb2-20e_ithaca365.py'}


@pytest.mark.parametrize('name', sorted(LSS))
@pytest.mark.parametrize('asyncdepth', [False, True], ids=['baseline', 'asyncdepth'])
def test_paper_lift_splat_heads_on_0p8_m_cells(name, asyncdepth):
    """The authors' head resolution: 128 x 128 cells of 0.8 m on Lyft, 64 x 64 on
    Ithaca365 (their LSSFPN after the residual encoder), frustum z in [-10, 10)."""
    import torch
    from mmdet3d.utils import register_all_modules

    import asyncdepth_plugin  # noqa: F401
    register_all_modules(init_default_scope=True)
    path = (osp.join(REPO, 'configs', 'asyncdepth', 'lss-asyncdepth_' + LSS[name][4:])
            if asyncdepth else osp.join(REPO, 'configs', 'lss', LSS[name]))
    cfg = Config.fromfile(path)
    model = MODELS.build(cfg.model)
    head = model.bbox_head
    cells = [c * head.train_cfg['out_size_factor'] for c in model.view_transform.cell_size]
    assert cells == pytest.approx([0.8, 0.8])
    expect = (128, 128) if name == 'lyft' else (64, 64)
    assert tuple(head.train_cfg['grid_size'][:2]) == tuple(2 * e for e in expect)
    assert model.view_transform.pool_range[2::3] == [-10.0, 10.0]
    assert len(model.view_transform.downsample) == 9            # 3 x (conv, BN, ReLU)
    bev = torch.randn(1, 80, expect[0] * 2, expect[1] * 2)
    model.eval()
    with torch.no_grad():
        feats = model.bev_neck(model.bev_backbone(model.view_transform.downsample(bev)))
        heatmap = head(feats)[0][0]['heatmap']
    assert tuple(heatmap.shape[-2:]) == expect


@pytest.mark.parametrize('folder,prefix', [('fcos3d', 'fcos3d'),
                                           ('asyncdepth', 'fcos3d-asyncdepth')])
@pytest.mark.parametrize('dataset', ['lyft-resplit', 'ithaca365'])
def test_fcos3d_stage_2_is_stage_1_fine_tuned_from_its_checkpoint(folder, prefix, dataset):
    stage1 = f'{prefix}_r101-caffe-dcn_fpn_head-gn_4xb4-20e_{dataset}-mono3d'
    one = Config.fromfile(osp.join(REPO, 'configs', folder, stage1 + '.py'))
    two = Config.fromfile(osp.join(REPO, 'configs', folder, stage1 + '_finetune.py'))
    assert two.load_from == f'work_dirs/{stage1}/epoch_20.pth'   # stage 1's default work dir
    assert one.model.train_cfg.code_weight[2] == 0.2
    assert two.model.train_cfg.code_weight == [1.0] * 7
    assert one.optim_wrapper.optimizer.lr == 0.002 and two.optim_wrapper.optimizer.lr == 0.001
    assert two.train_cfg.max_epochs == 20
    a, b = one.to_dict(), two.to_dict()
    a['model']['train_cfg'].pop('code_weight')
    b['model']['train_cfg'].pop('code_weight')
    a['optim_wrapper']['optimizer'].pop('lr')
    b['optim_wrapper']['optimizer'].pop('lr')
    a.pop('load_from')
    b.pop('load_from')
    assert a == b                                               # the rest is stage 1


LSS_DATA = {
    'lyft': dict(hw=(384, 800), resize=((0.60, 0.72), (0.66, 0.66)), crop=(0.17, 0.17),
                 pcr=[-51.2, -51.2, -5.0, 51.2, 51.2, 3.0], cams=6, tasks=5),
    'ithaca365': dict(hw=(384, 896), resize=((0.42, 0.54), (0.48, 0.48)), crop=(0.0, 0.0),
                      pcr=[0.0, -25.6, -5.0, 51.2, 25.6, 3.0], cams=2, tasks=2),
}


@pytest.mark.parametrize('name', sorted(LSS))
def test_paper_lift_splat_settings(name):
    """Image size, crop, depth bins, BEV range, where and how wide AsyncDepth joins, the
    frozen / pretrained settings and the schedule of the paper-setting Lift-Splat pair."""
    from asyncdepth_plugin.engine import find_transforms
    exp = LSS_DATA[name]
    base = Config.fromfile(osp.join(REPO, 'configs', 'lss', LSS[name]))
    ad = Config.fromfile(osp.join(REPO, 'configs', 'asyncdepth',
                                  'lss-asyncdepth_' + LSS[name][4:]))
    for cfg in (base, ad):
        (train_aug, ), (test_aug, val_aug) = (find_transforms(cfg, 'RandomImageAug3D', w)
                                              for w in ('train', 'test'))
        assert test_aug == val_aug
        assert tuple(train_aug.final_hw) == tuple(test_aug.final_hw) == exp['hw']
        assert (tuple(train_aug.resize_lim), tuple(test_aug.resize_lim)) == exp['resize']
        assert tuple(train_aug.bot_pct_lim) == tuple(test_aug.bot_pct_lim) == exp['crop']
        assert find_transforms(cfg, 'LoadMultiViewImageFromFiles', 'train')[0].num_views == (
            exp['cams'])
        m = cfg.model
        assert m.point_cloud_range == exp['pcr'] and m.cell_size == [0.4, 0.4]
        assert tuple(m.view_transform.dbound) == (1.0, 60.0, 0.5)
        assert m.view_transform.out_channels == 80 and m.view_transform.downsample == 2
        assert m.img_backbone.type == 'mmdet.SwinTransformer' and m.img_backbone.depths == [
            2, 2, 6, 2]
        assert m.img_backbone.init_cfg is None and not cfg.allow_random_init   # refused
        assert [h.type for h in cfg.custom_hooks] == ['RequirePretrainedHook']
        assert len(m.bbox_head.tasks) == exp['tasks']
        keys = cfg.optim_wrapper.paramwise_cfg.custom_keys
        assert keys.img_backbone.lr_mult == 0.1
        assert keys.absolute_pos_embed.decay_mult == 0
        assert keys.relative_position_bias_table.decay_mult == 0
        assert cfg.optim_wrapper.optimizer.lr == 1e-4 and cfg.train_dataloader.batch_size == 2
        assert [s.type for s in cfg.param_scheduler][:3] == [
            'LinearLR', 'CosineAnnealingLR', 'CosineAnnealingLR']
        assert [s.get('eta_min_ratio') for s in cfg.param_scheduler[1:3]] == [5.0, 5e-5]
    # AsyncDepth: the authors' depth branch (pretrained-style: BN frozen, raw metres),
    # its stride-8 level joined before the depth net, 256 + 128 wide
    fd = ad.model.depth_featurizer
    assert fd.backbone.depth == 18 and fd.backbone.in_channels == 1 and fd.backbone.norm_eval
    assert fd.neck.out_channels == 128 and fd.get('depth_encoding', 'raw') == 'raw'
    assert ad.model.fusion.depth_levels == [0]
    from mmdet3d.utils import register_all_modules

    import asyncdepth_plugin  # noqa: F401
    register_all_modules(init_default_scope=True)
    model = MODELS.build(ad.model)
    assert model.view_transform.depth_net.in_channels == 256 + 128
    assert model.view_transform.num_bins == 118
    assert isinstance(model.img_neck.fpn_convs[1], torch.nn.Identity)
    assert isinstance(model.depth_featurizer.neck.fpn_convs[1], torch.nn.Identity)
    assert not isinstance(model.depth_featurizer.neck.fpn_convs[0], torch.nn.Identity)


ASYNCDEPTH_PAPER = sorted([osp.join('asyncdepth', PAPER[k]) for k in PAPER] + [
    osp.join('asyncdepth', 'lss-asyncdepth_' + LSS[k][4:]) for k in LSS])


class _Runner:
    def __init__(self, cfg, model=None):
        self.cfg, self.model = cfg, model


@pytest.mark.parametrize('rel', ASYNCDEPTH_PAPER, ids=osp.basename)
def test_the_depth_resnet_starts_from_the_authors_imagenet_checkpoint(rel, tmp_path):
    """The paper configs name the authors' resnet18_v1c as a local file; a training run
    whose file is missing stops before mmengine initialises the weights, naming the file
    and the options; allow_random_init=True starts that part random and says so."""
    import logging

    from mmengine.logging import MMLogger
    from torch import nn

    from asyncdepth_plugin.engine import RequirePretrainedHook
    cfg = Config.fromfile(osp.join(REPO, 'configs', rel))
    init = cfg.model.depth_featurizer.backbone.init_cfg
    assert init == dict(type='Pretrained', checkpoint='checkpoints/resnet18_v1c.pth')
    key = 'img_backbone' if cfg.model.type == 'AsyncDepthLSSDetector' else 'backbone'
    image_ckpt = tmp_path / 'image.pth'
    image_ckpt.write_bytes(b'')
    cfg.model[key].init_cfg = dict(type='Pretrained', checkpoint=str(image_ckpt))
    missing = str(tmp_path / 'resnet18_v1c.pth')
    cfg.model.depth_featurizer.backbone.init_cfg.checkpoint = missing
    hook = RequirePretrainedHook(backbone_key=key)
    with pytest.raises(RuntimeError) as err:
        hook.before_run(_Runner(cfg))
    msg = str(err.value)
    assert missing in msg and 'allow_random_init=True' in msg
    assert 'model.depth_featurizer.backbone.init_cfg.checkpoint' in msg
    assert 'depth_featurizer_init=PATH' in msg and f'model.{key}' not in msg.replace(
        'model.depth_featurizer', '')
    # the file there: the run goes on
    open(missing, 'wb').close()
    RequirePretrainedHook(backbone_key=key).before_run(_Runner(cfg))
    # allowed: the missing file's backbone starts from ResNet's random init, and the log
    # names it
    import os
    os.remove(missing)
    cfg.allow_random_init = True
    model = nn.Module()
    model.depth_featurizer = MODELS.build(cfg.model.depth_featurizer)
    logger = MMLogger.get_current_instance()
    records = []
    handler = logging.Handler()
    handler.emit = records.append
    logger.addHandler(handler)
    try:
        RequirePretrainedHook(backbone_key=key).before_run(_Runner(cfg, model))
    finally:
        logger.removeHandler(handler)
    said = ' '.join(r.getMessage() for r in records)
    assert 'RANDOM' in said and 'model.depth_featurizer.backbone' in said and missing in said
    assert model.depth_featurizer.backbone.init_cfg[0]['type'] == 'Kaiming'
    model.depth_featurizer.init_weights()              # no FileNotFoundError


def test_a_missing_image_checkpoint_is_refused_too(tmp_path):
    from asyncdepth_plugin.engine import RequirePretrainedHook
    cfg = Config.fromfile(osp.join(REPO, 'configs', 'lss', LSS['lyft']))
    cfg.model.img_backbone.init_cfg = dict(type='Pretrained',
                                           checkpoint=str(tmp_path / 'swin.pth'))
    with pytest.raises(RuntimeError, match='swin.pth'):
        RequirePretrainedHook(backbone_key='img_backbone').before_run(_Runner(cfg))


@pytest.mark.parametrize('rel', [
    'asyncdepth/lss-asyncdepth_r18-scratch_resnet-bev_centerhead_1xb2-3000it_synthtown-lyft.py',
    'asyncdepth/fcos3d-asyncdepth_r18-scratch_fpn_head-gn_1xb4-3000it_synthtown-lyft-mono3d.py'],
    ids=['lss', 'fcos3d'])
def test_the_cpu_configs_train_the_depth_branch_from_random_init(rel):
    cfg = Config.fromfile(osp.join(REPO, 'configs', rel))
    assert cfg.model.depth_featurizer.backbone.init_cfg is None
    assert cfg.get('allow_random_init', True) or not cfg.get('custom_hooks')


@pytest.mark.parametrize('rel', ASYNCDEPTH_PAPER, ids=osp.basename)
def test_past_points_pass_the_authors_range_filter_in_lift_splat_only(rel):
    from asyncdepth_plugin.engine import find_transforms
    cfg = Config.fromfile(osp.join(REPO, 'configs', rel))
    steps = [t for w in ('train', 'test') for t in find_transforms(cfg, 'AsyncDepthRenderer', w)]
    assert len(steps) == 3
    if cfg.model.type == 'AsyncDepthLSSDetector':
        expect = LSS_DATA['lyft' if 'lyft' in rel else 'ithaca365']['pcr']
        assert all(list(t.point_range) == expect == cfg.model.point_cloud_range
                   for t in steps)
    else:
        assert all(t.get('point_range') is None for t in steps)   # FCOS3D: as the authors


@pytest.mark.parametrize('dataset', ['lyft-resplit', 'ithaca365'])
@pytest.mark.parametrize('folder,prefix', [('fcos3d', 'fcos3d'),
                                           ('asyncdepth', 'fcos3d-asyncdepth')])
def test_fcos3d_box_loss_beta_is_the_authors(folder, prefix, dataset):
    name = f'{prefix}_r101-caffe-dcn_fpn_head-gn_4xb4-20e_{dataset}-mono3d.py'
    cfg = Config.fromfile(osp.join(REPO, 'configs', folder, name))
    loss = cfg.model.bbox_head.loss_bbox
    assert loss.type == 'mmdet.SmoothL1Loss' and loss.beta == pytest.approx(1.0 / 7.0)
    from mmdet3d.utils import register_all_modules

    import asyncdepth_plugin  # noqa: F401
    register_all_modules(init_default_scope=True)
    assert MODELS.build(cfg.model.bbox_head.loss_bbox).beta == pytest.approx(1.0 / 7.0)


@pytest.mark.parametrize('rel', ASYNCDEPTH_PAPER, ids=osp.basename)
def test_the_depth_resnet_bn_affine_trains_except_in_ithaca365_fcos3d(rel):
    """The authors' "bn_grad": BN weights and biases of the depth ResNet train in their Lyft
    FCOS3D and both Lift-Splat configs, not in their Ithaca365 FCOS3D config; the BN
    statistics are frozen everywhere (norm_eval)."""
    cfg = Config.fromfile(osp.join(REPO, 'configs', rel))
    frozen = 'fcos3d' in rel and 'ithaca365' in rel
    for feat in (cfg.model.depth_featurizer, cfg.depth_featurizers.learned):
        assert feat.backbone.norm_cfg.requires_grad is not frozen
        assert feat.backbone.norm_eval
    from mmdet3d.utils import register_all_modules

    import asyncdepth_plugin  # noqa: F401
    register_all_modules(init_default_scope=True)
    net = MODELS.build(cfg.model.depth_featurizer).backbone
    assert net.bn1.weight.requires_grad is not frozen
    assert net.layer1[0].conv1.weight.requires_grad


@pytest.mark.parametrize('name', sorted(LSS))
@pytest.mark.parametrize('asyncdepth', [False, True], ids=['baseline', 'asyncdepth'])
def test_lift_splat_pixel_conventions_are_the_authors(name, asyncdepth):
    """Where a pixel convention changes what the model sees: the frustum columns on
    linspace(0, W - 1, w), the rotation of the raw image about its centre before the
    resize (rotate_first) and depth targets only inside the raw image."""
    from asyncdepth_plugin.engine import find_transforms
    path = (osp.join(REPO, 'configs', 'asyncdepth', 'lss-asyncdepth_' + LSS[name][4:])
            if asyncdepth else osp.join(REPO, 'configs', 'lss', LSS[name]))
    cfg = Config.fromfile(path)
    vt = cfg.model.view_transform
    assert vt.pixel_positions == 'linspace' and vt.depth_target_raw_bounds
    (train_aug, ) = find_transforms(cfg, 'RandomImageAug3D', 'train')
    assert train_aug.rotate_first and tuple(train_aug.rot_lim) == (-5.4, 5.4)


@pytest.mark.parametrize('rel', ASYNCDEPTH_PAPER, ids=osp.basename)
def test_ithaca365_training_draws_among_the_10_best_ranked_traversals(rel):
    """The authors' Ithaca365 configs (LimitOrPadTraversals use_only_first_n=10, training
    only); Lyft draws among all, the test pipelines take the first N."""
    from asyncdepth_plugin.engine import find_transforms
    cfg = Config.fromfile(osp.join(REPO, 'configs', rel))
    train = find_transforms(cfg, 'LoadPastTraversals', 'train')
    test = find_transforms(cfg, 'LoadPastTraversals', 'test')
    assert len(train) == 1 and train[0].select == 'random'
    assert train[0].get('top_k') == (10 if 'ithaca365' in rel else None)
    assert test and all(t.select == 'first' and t.get('top_k') is None for t in test)
