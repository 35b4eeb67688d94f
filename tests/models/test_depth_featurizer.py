"""DepthFeaturizer and DownsampleAverage: shapes, masked pooling over traversals, depth
encodings, multi-view folding."""
import pytest
import torch
from mmdet3d.registry import MODELS

from asyncdepth_plugin.models import encode_depth, pool_traversals


def test_masked_mean_ignores_missing_traversals_and_max_too():
    feats = torch.randn(2, 3, 4, 5, 6)
    mask = torch.tensor([[True, False, True], [False, False, False]])
    mean = pool_traversals(feats, mask, 'mean')
    torch.testing.assert_close(mean[0], (feats[0, 0] + feats[0, 2]) / 2)
    assert torch.equal(mean[1], torch.zeros_like(mean[1]))           # nothing real: zeros
    poisoned = feats.clone()
    poisoned[0, 1] = 1e6                                             # a masked traversal
    torch.testing.assert_close(pool_traversals(poisoned, mask, 'mean'), mean)
    mx = pool_traversals(poisoned, mask, 'max')
    torch.testing.assert_close(mx[0], torch.maximum(feats[0, 0], feats[0, 2]))
    assert torch.equal(mx[1], torch.zeros_like(mx[1]))
    with pytest.raises(ValueError, match='mode'):
        pool_traversals(feats, mask, 'median')


def test_depth_featurizer_levels_match_an_fcos3d_fpn():
    model = MODELS.build(dict(type='DepthFeaturizer'))
    model.train()
    depth = torch.full((2, 3, 64, 96), -1.0)
    depth[:, :, 40:, :] = torch.linspace(2, 30, 24)[:, None]
    mask = torch.tensor([[True, True, False], [True, False, False]])
    out = model(depth, mask)
    assert [tuple(o.shape) for o in out] == [(2, 128, 8, 12), (2, 128, 4, 6), (2, 128, 2, 3),
                                             (2, 128, 1, 2), (2, 128, 1, 1)]
    sum(o.sum() for o in out).backward()
    assert model.backbone.conv1.weight.grad.abs().sum() > 0
    assert model.backbone.conv1.in_channels == 1
    # a masked traversal's content does not change the output (eval: BN statistics fixed)
    model.eval()
    with torch.no_grad():
        a = model(depth, mask)
        d2 = depth.clone()
        d2[0, 2] = 50.0
        b = model(d2, mask)
    for x, y in zip(a, b):
        torch.testing.assert_close(x, y)
    with pytest.raises(ValueError, match='mask'):
        model(depth, mask[:, :2])


def test_downsample_average_values():
    model = MODELS.build(dict(type='DownsampleAverage', strides=(8, 16)))
    depth = torch.stack([torch.full((32, 48), 10.0), torch.full((32, 48), 20.0),
                         torch.full((32, 48), 99.0)])[None]
    out = model(depth, torch.tensor([[True, True, False]]))
    assert [tuple(o.shape) for o in out] == [(1, 1, 4, 6), (1, 1, 2, 3)]
    assert torch.allclose(out[0], torch.full_like(out[0], 15.0))


def test_depth_encodings_keep_empty_pixels_apart():
    depth = torch.tensor([[-1.0, 1.0, 10.0, 90.0]])
    assert torch.equal(encode_depth(depth, 'raw'), depth)
    scaled = encode_depth(depth, 'scaled', 50.0)
    torch.testing.assert_close(scaled, torch.tensor([[-1.0, 0.02, 0.2, 1.8]]))
    inverse = encode_depth(depth, 'inverse', 1.0)
    torch.testing.assert_close(inverse, torch.tensor([[-1.0, 1.0, 0.1, 1 / 90]]))
    assert (scaled[:, 1:] > 0).all() and (inverse[:, 1:] > 0).all()
    assert depth[0, 0] == -1.0                                       # input untouched
    with pytest.raises(ValueError, match='encoding'):
        encode_depth(depth, 'log')
    # the featurizer sees the encoding: metres / 50 and raw metres give other features
    torch.manual_seed(0)
    raw = MODELS.build(dict(type='DepthFeaturizer')).eval()
    torch.manual_seed(0)
    enc = MODELS.build(dict(type='DepthFeaturizer', depth_encoding='scaled',
                            depth_scale=50.0)).eval()
    d = torch.full((1, 1, 64, 64), 25.0)
    m = torch.ones(1, 1, dtype=torch.bool)
    with torch.no_grad():
        assert not torch.allclose(raw(d, m)[0], enc(d, m)[0])
        torch.testing.assert_close(enc(d, m)[0], raw(d / 50.0, m)[0])


@pytest.mark.parametrize('kind', ['DepthFeaturizer', 'DownsampleAverage',
                                  'CompactDepthFeaturizer'])
def test_multi_view_input_is_per_image_camera_major(kind):
    """(B, N, T, H, W) gives the per-image features of the (B * N, T, H, W) input, image
    b * N + n; a (B, T) mask applies to every camera."""
    model = MODELS.build(dict(type=kind)).eval()
    gen = torch.Generator().manual_seed(0)
    depth = torch.rand(2, 3, 4, 64, 96, generator=gen) * 40
    depth[depth < 10] = -1.0
    mask = torch.tensor([[True, True, False, False], [True, True, True, False]])
    with torch.no_grad():
        multi = model(depth, mask)
        per_view = model(depth.reshape(6, 4, 64, 96), mask[:, None].expand(2, 3, 4).reshape(6, 4))
        single = model(depth[1, 2:3], mask[1:2])                 # sample 1, camera 2
        per_camera_mask = model(depth, mask[:, None].expand(2, 3, 4))
    for m, p, s, c in zip(multi, per_view, single, per_camera_mask):
        assert m.shape[0] == 6
        torch.testing.assert_close(m, p)
        torch.testing.assert_close(m[5:6], s)
        torch.testing.assert_close(m, c)
    with pytest.raises(ValueError, match=r'\(B, N, T, H, W\)'):
        model(depth, mask[:, :2])
