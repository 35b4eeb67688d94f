"""CompactDepthFeaturizer: per-pixel traversal statistics, levels, invariance, input stride
and space to depth."""
import pytest
import torch
from mmdet3d.registry import MODELS

from asyncdepth_plugin.models import encode_depth, traversal_statistics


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
