from .figures import (
                      build_test_dataset,
                      draw_depth_overlay,
                      draw_detections,
                      prepare_sample,
                      study_figures,
)

__all__ = ['draw_depth_overlay', 'draw_detections', 'study_figures', 'prepare_sample',
           'build_test_dataset']
