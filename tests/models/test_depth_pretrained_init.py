"""The depth branch of the paper configs loads an ImageNet ResNet-18 as the authors' loader
does (mmengine's non-strict ``Pretrained`` init): layers 1-4 take the checkpoint's weights;
the 1-channel ``conv1`` takes nothing from an RGB checkpoint, neither from a deep stem
(``resnet18_v1c``: ``stem.*`` keys, conv1 / bn1 missing) nor from a 3-channel ``conv1`` (a
shape mismatch, skipped with a warning), and keeps its random initialisation."""
import os.path as osp

import pytest
import torch
from conftest import REPO
from mmdet3d.registry import MODELS
from mmengine.config import Config

import asyncdepth_plugin  # noqa: F401

PAPER = osp.join(REPO, 'configs', 'asyncdepth',
                 'lss-asyncdepth_swin-t_resnet-bev_centerhead_4xb2-20e_lyft-resplit.py')


def _rgb_checkpoint(path, deep_stem):
    """An RGB ResNet-18 checkpoint written as mmcv's model zoo files are (``state_dict``)."""
    from mmdet.models.backbones import ResNet
    torch.manual_seed(1)
    net = ResNet(depth=18, in_channels=3, deep_stem=deep_stem)   # deep stem: ResNetV1c
    for p in net.parameters():                          # recognisable, not an init value
        p.data.normal_(0.0, 1.0)
    sd = net.state_dict()
    torch.save(dict(state_dict=sd, meta=dict()), str(path))
    return sd


@pytest.mark.parametrize('deep_stem', [True, False], ids=['resnet18_v1c', 'rgb_conv1'])
def test_the_depth_resnet_loads_layers_1_to_4_and_keeps_its_own_stem(deep_stem, tmp_path):
    cfg = Config.fromfile(PAPER)
    feat = cfg.model.depth_featurizer.to_dict()
    assert feat['backbone']['init_cfg']['type'] == 'Pretrained'
    ckpt = tmp_path / 'rgb.pth'
    sd = _rgb_checkpoint(ckpt, deep_stem)
    assert ('stem.0.weight' in sd) == deep_stem and ('conv1.weight' in sd) != deep_stem
    feat['backbone']['init_cfg']['checkpoint'] = str(ckpt)
    torch.manual_seed(0)
    featurizer = MODELS.build(feat)
    stem_before = {k: v.clone() for k, v in featurizer.backbone.state_dict().items()
                   if k.startswith(('conv1.', 'bn1.'))}
    featurizer.init_weights()                                  # no error: non-strict
    net = featurizer.backbone
    assert net.conv1.weight.shape == (64, 1, 7, 7)
    loaded = {k: v for k, v in net.state_dict().items() if k.startswith('layer')}
    assert len(loaded) > 60 and all(torch.equal(v, sd[k]) for k, v in loaded.items())
    # the 1-channel conv1 takes nothing from the checkpoint (a deep stem, or 3 input
    # channels): its random initialisation stays; bn1 loads where the names match
    after = net.state_dict()
    assert torch.equal(after['conv1.weight'], stem_before['conv1.weight'])
    for k in (k for k in stem_before if k.startswith('bn1.')):
        assert torch.equal(after[k], stem_before[k] if deep_stem else sd[k]), k
