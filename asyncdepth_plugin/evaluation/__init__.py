from .accumulate import accumulate_class
from .detection_eval import DEFAULT_RANGES, TP_METRICS, evaluate_detections
from .frame_boxes import FrameBoxes

__all__ = ['FrameBoxes', 'evaluate_detections', 'accumulate_class', 'DEFAULT_RANGES',
           'TP_METRICS']
