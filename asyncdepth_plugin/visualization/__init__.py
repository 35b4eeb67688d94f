from .figures import (
                      build_test_dataset,
                      draw_depth_overlay,
                      draw_detections,
                      draw_sample_figures,
                      prepare_sample,
)

__all__ = ['draw_depth_overlay', 'draw_detections', 'draw_sample_figures',
           'prepare_sample', 'build_test_dataset']
