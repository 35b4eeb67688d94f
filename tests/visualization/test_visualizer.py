"""AsyncDepthLocalVisualizer: the past-depth panel colours depth on an absolute scale, the
farthest depth per pixel over the real traversals, and it is the configs' visualizer."""
import os.path as osp

import numpy as np
from conftest import REPO
from matplotlib import colormaps

from asyncdepth_plugin.visualization import AsyncDepthLocalVisualizer, farthest_past_depth


def _vis():
    name = 'test_visualizer'
    if AsyncDepthLocalVisualizer.check_instance_created(name):
        return AsyncDepthLocalVisualizer.get_instance(name)
    return AsyncDepthLocalVisualizer.get_instance(name, min_height=1)


def test_depth_is_coloured_on_the_absolute_scale():
    # two regions of one depth each: each gets the colour of its depth on 0..max_depth
    # (not the colour map stretched over the drawn points)
    img = np.zeros((60, 100, 3), np.uint8)
    for depth in (15.0, 45.0):
        d = np.full((60, 100), -1.0, np.float32)
        d[20:40, 30:70] = depth
        out = _vis().draw_past_depth_panel(img, depth=d).astype(float)
        got = out[25:35, 40:60].reshape(-1, 3).mean(0)
        want = 255 * np.asarray(colormaps['jet'](depth / 60.0)[:3]) * 0.7     # alpha 0.7
        other = 255 * np.asarray(colormaps['jet']((60 - depth) / 60.0)[:3]) * 0.7
        assert np.abs(got - want).sum() < np.abs(got - other).sum()
        assert np.abs(got - want).max() < 40
        assert out[5, 5].max() < 10                           # no point: the dimmed image


def test_farthest_past_depth_over_real_traversals():
    d = np.full((3, 2, 2), -1.0, np.float32)
    d[0, 0, 0], d[1, 0, 0], d[2, 0, 0] = 5.0, 9.0, 30.0
    d[0, 1, 1] = 4.0
    out = farthest_past_depth(d, np.array([True, True, False]))     # slot 2 is padding
    assert out[0, 0] == 9.0 and out[1, 1] == 4.0 and out[0, 1] == -1.0


def test_the_configs_use_it():
    from asyncdepth_plugin.engine import load_config
    cfg = load_config(osp.join(REPO, 'configs', 'asyncdepth', 'fcos3d-asyncdepth_r18-scratch_'
                               'fpn_head-gn_1xb4-3000it_synthtown-lyft-mono3d.py'))
    assert cfg.visualizer.type == 'AsyncDepthLocalVisualizer'
    assert cfg.default_hooks.visualization_past_depth.type == 'PastDepthVisualizationHook'
    # the package import registers the visualizer and its hook
    assert cfg.custom_imports.imports == ['asyncdepth_plugin']
    from mmdet3d.registry import HOOKS, VISUALIZERS
    assert VISUALIZERS.get('AsyncDepthLocalVisualizer') is not None
    assert HOOKS.get('PastDepthVisualizationHook') is not None
