"""FusionConcat: concatenation per level and the optional projection."""
import pytest
import torch
from mmdet3d.registry import MODELS


def test_fusion_concat_and_projection():
    img = (torch.randn(2, 256, 8, 12), torch.randn(2, 256, 4, 6))
    dep = (torch.randn(2, 128, 8, 12), torch.randn(2, 128, 4, 6))
    widened = MODELS.build(dict(type='FusionConcat'))(img, dep)
    assert widened[0].shape == (2, 384, 8, 12)
    assert torch.equal(widened[1][:, :256], img[1]) and torch.equal(widened[1][:, 256:], dep[1])
    proj = MODELS.build(dict(type='FusionConcat', img_channels=256, depth_channels=128,
                             out_channels=256, num_levels=2))(img, dep)
    assert [tuple(p.shape) for p in proj] == [(2, 256, 8, 12), (2, 256, 4, 6)]
    with pytest.raises(ValueError, match='level 1'):
        MODELS.build(dict(type='FusionConcat'))(img, (dep[0], dep[1][:, :, :3]))
