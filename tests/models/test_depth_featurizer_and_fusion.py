"""DepthFeaturizer, DownsampleAverage, FusionConcat: shapes, masked pooling, gradients."""
import pytest
import torch
from mmdet3d.registry import MODELS

from asyncdepth_plugin.models import encode_depth, pool_traversals, traversal_statistics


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


def test_traversal_statistics_values_and_order_invariance():
    depth = torch.full((1, 3, 2, 2), -1.0)
    depth[0, 0, 0, 0], depth[0, 1, 0, 0] = 10.0, 30.0          # two traversals see pixel (0, 0)
    depth[0, 2, 0, 0] = 99.0                                  # a masked one: ignored
    depth[0, 1, 1, 1] = 20.0
    mask = torch.tensor([[True, True, False]])
    s = traversal_statistics(depth, mask, 'scaled', 10.0)
    torch.testing.assert_close(s[0, :, 0, 0], torch.tensor([1.0, 2.0, 1.0, 3.0]))
    torch.testing.assert_close(s[0, :, 1, 1], torch.tensor([0.5, 2.0, 2.0, 2.0]))
    torch.testing.assert_close(s[0, :, 0, 1], torch.tensor([0.0, -1.0, -1.0, -1.0]))
    perm = torch.tensor([2, 0, 1])
    torch.testing.assert_close(traversal_statistics(depth[:, perm], mask[:, perm]),
                               traversal_statistics(depth, mask))


@pytest.mark.parametrize('encoding', ['raw', 'scaled', 'inverse'])
def test_traversal_statistics_match_the_encoded_per_pixel_definition(encoding):
    """min / max / mean of the ENCODED depths of the real traversals with a point (the
    function takes the extremes on metres: the encodings are monotonic)."""
    g = torch.Generator().manual_seed(0)
    depth = torch.rand(2, 5, 6, 7, generator=g) * 60
    depth[torch.rand(depth.shape, generator=g) < 0.5] = -1.0
    depth[0, :, 0, 0] = -1.0                                   # no traversal: empty
    depth[1, 2, 1, 1] = 0.0                                    # 0 m counts as empty
    mask = torch.tensor([[True, True, True, True, False], [True, True, True, False, False]])
    enc = encode_depth(depth, encoding, 10.0)
    valid = (depth > 0) & mask[:, :, None, None]
    expected = torch.full((2, 4, 6, 7), -1.0)
    for b in range(2):
        for i in range(6):
            for j in range(7):
                v = enc[b, valid[b, :, i, j], i, j]
                expected[b, 0, i, j] = len(v) / mask[b].sum()
                if len(v):
                    expected[b, 1:, i, j] = torch.stack([v.mean(), v.min(), v.max()])
    assert (expected[:, 0] == 0).any() and (expected[:, 0] == 1).any()
    torch.testing.assert_close(traversal_statistics(depth, mask, encoding, 10.0), expected)
    with pytest.raises(ValueError, match='encoding'):
        traversal_statistics(depth, mask, 'log')


def test_compact_featurizer_levels_and_invariance():
    model = MODELS.build(dict(type='CompactDepthFeaturizer')).eval()
    depth = torch.full((2, 4, 64, 96), -1.0)
    depth[:, :, 40:, :] = torch.linspace(2, 30, 24)[:, None]
    depth[:, 1, 30:40, :] = 45.0
    mask = torch.tensor([[True, True, True, False], [True, True, False, False]])
    with torch.no_grad():
        out = model(depth, mask)
        shuffled = model(depth[:, [3, 1, 0, 2]], mask[:, [3, 1, 0, 2]])
        poisoned = depth.clone()
        poisoned[0, 3] = 7.0                                   # masked traversal content
        same = model(poisoned, mask)
    assert [tuple(o.shape) for o in out] == [(2, 128, 8, 12), (2, 128, 4, 6), (2, 128, 2, 3),
                                             (2, 128, 1, 2), (2, 128, 1, 1)]
    for a, b, c in zip(out, shuffled, same):
        torch.testing.assert_close(a, b)
        torch.testing.assert_close(a, c)
    assert model.out_channels == 128
    # input_stride 2 with an FPN from level 0 keeps the image strides
    strided = MODELS.build(dict(type='CompactDepthFeaturizer', input_stride=2, neck=dict(
        type='mmdet.FPN', in_channels=[32, 64, 128, 256], out_channels=64, start_level=0,
        add_extra_convs='on_output', num_outs=5, relu_before_extra_convs=True))).eval()
    with torch.no_grad():
        assert [tuple(o.shape[-2:]) for o in strided(depth, mask)] == [
            (8, 12), (4, 6), (2, 3), (1, 2), (1, 1)]


def test_input_stride_pools_each_traversal_map_before_the_statistics():
    """A 2 x 2 cell holds the farthest point of each traversal's map (the map rendered at
    half resolution), so the statistics count traversals per cell, not per pixel."""
    model = MODELS.build(dict(type='CompactDepthFeaturizer', input_stride=2,
                              depth_encoding='scaled', depth_scale=10.0))
    depth = torch.full((1, 3, 4, 5), -1.0)
    depth[0, 0, 0, 0], depth[0, 0, 1, 1] = 10.0, 30.0      # traversal 0: two points, cell 0
    depth[0, 1, 0, 1] = 20.0                                # traversal 1: one point, cell 0
    depth[0, 2, 3, 4] = 50.0                                # the odd column's cell (1, 2)
    mask = torch.ones(1, 3, dtype=torch.bool)
    s = model.statistics(depth, mask)
    assert tuple(s.shape) == (1, 4, 2, 3)
    # frac 2 / 3 of the traversals; per traversal its farthest point (3.0, 2.0)
    torch.testing.assert_close(s[0, :, 0, 0], torch.tensor([2 / 3, 2.5, 2.0, 3.0]))
    torch.testing.assert_close(s[0, :, 1, 2], torch.tensor([1 / 3, 5.0, 5.0, 5.0]))
    torch.testing.assert_close(s[0, :, 0, 1], torch.tensor([0.0, -1.0, -1.0, -1.0]))
    # pooling the statistics instead counts 1 / 3: no single pixel has two traversals
    pooled_after = torch.nn.functional.max_pool2d(
        traversal_statistics(depth, mask, 'scaled', 10.0), 2, 2, ceil_mode=True)
    torch.testing.assert_close(pooled_after[0, 0, 0, 0], torch.tensor(1 / 3))


def test_space_to_depth_keeps_every_full_resolution_statistic_as_a_channel():
    """input_reduce='space_to_depth': the full-resolution statistics, each 2 x 2 cell's
    pixels stacked as channels (nothing dropped, unlike max-pooling), odd sizes padded
    with empty pixels; the backbone must take the 16 channels."""
    lite = dict(type='mmdet.ResNet', depth=18, in_channels=16, base_channels=16,
                num_stages=4, out_indices=(0, 1, 2, 3), style='pytorch', norm_eval=False,
                norm_cfg=dict(type='BN', requires_grad=True), init_cfg=None)
    fpn = dict(type='mmdet.FPN', in_channels=[16, 32, 64, 128], out_channels=32,
               start_level=0, add_extra_convs='on_output', num_outs=5,
               relu_before_extra_convs=True)
    model = MODELS.build(dict(type='CompactDepthFeaturizer', input_stride=2,
                              input_reduce='space_to_depth', backbone=lite, neck=fpn,
                              depth_encoding='scaled', depth_scale=10.0)).eval()
    depth = torch.full((1, 3, 4, 5), -1.0)
    depth[0, 0, 0, 0], depth[0, 0, 1, 1] = 10.0, 30.0      # the near point survives too
    depth[0, 1, 0, 1] = 20.0
    depth[0, 2, 3, 4] = 50.0                                # the odd column's cell (1, 2)
    mask = torch.ones(1, 3, dtype=torch.bool)
    s = model.statistics(depth, mask)
    assert tuple(s.shape) == (1, 16, 2, 3)
    full = traversal_statistics(depth, mask, 'scaled', 10.0)
    for i in range(2):
        for j in range(2):
            # channel 4 * k + 2 * i + j: statistic k of pixel (i, j) of the cell
            torch.testing.assert_close(s[0, 2 * i + j::4, 0, 0], full[0, :, i, j])
    torch.testing.assert_close(s[0, 2::4, 1, 2], full[0, :, 3, 4])      # (1, 0) of its cell
    for padded in (1, 3):                                               # column 5
        torch.testing.assert_close(s[0, padded::4, 1, 2], torch.tensor([0.0, -1.0, -1.0, -1.0]))
    with torch.no_grad():
        levels = model(torch.rand(2, 3, 64, 96) * 40, torch.ones(2, 3, dtype=torch.bool))
    assert [tuple(o.shape) for o in levels] == [(2, 32, 8, 12), (2, 32, 4, 6),
                                                (2, 32, 2, 3), (2, 32, 1, 2), (2, 32, 1, 1)]
    with pytest.raises(ValueError, match='in_channels=16'):
        MODELS.build(dict(type='CompactDepthFeaturizer', input_stride=2,
                          input_reduce='space_to_depth'))
    with pytest.raises(ValueError, match='input_reduce'):
        MODELS.build(dict(type='CompactDepthFeaturizer', input_reduce='avg'))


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
