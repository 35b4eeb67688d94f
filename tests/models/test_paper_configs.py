"""The paper-setting configs load, keep the stock model, and build."""
import os.path as osp

import pytest
from conftest import REPO
from mmdet3d.registry import MODELS
from mmengine.config import Config

PAPER = {
    'lyft': 'fcos3d-asyncdepth_r101-caffe-dcn_fpn_head-gn_4xb2-20e_lyft-resplit-mono3d.py',
    'ithaca365': 'fcos3d-asyncdepth_r101-caffe-dcn_fpn_head-gn_4xb2-20e_ithaca365-mono3d.py',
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
    stage1 = f'{prefix}_r101-caffe-dcn_fpn_head-gn_4xb2-20e_{dataset}-mono3d'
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
