"""Pictures: the registered visualizer with the past-depth panel
(:class:`AsyncDepthLocalVisualizer`, used by ``tools/test.py --show-dir``, the inferencer
and the drive video) and its hook, the drive video, and the paper's figures."""
from .figures import (
                      build_test_dataset,
                      draw_depth_overlay,
                      draw_detections,
                      draw_sample_figures,
                      prepare_sample,
)
from .hook import PastDepthVisualizationHook, attach_past_depth
from .visualizer import AsyncDepthLocalVisualizer, farthest_past_depth

__all__ = ['draw_depth_overlay', 'draw_detections', 'draw_sample_figures',
           'prepare_sample', 'build_test_dataset', 'AsyncDepthLocalVisualizer',
           'farthest_past_depth', 'PastDepthVisualizationHook', 'attach_past_depth']
