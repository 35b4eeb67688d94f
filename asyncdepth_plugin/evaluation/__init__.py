from .accumulate import accumulate_class, frame_offsets, greedy_match
from .asyncdepth_metric import AsyncDepthDetMetric
from .camera_fov import boxes_visible_in_camera
from .camera_merge import camera_boxes_to_ego, merge_camera_predictions
from .detection_eval import DEFAULT_RANGES, TP_METRICS, class_arrays, evaluate_detections
from .frame_boxes import FrameBoxes
from .report import format_tables, plot_pr_curves, save_report

__all__ = ['AsyncDepthDetMetric', 'FrameBoxes', 'evaluate_detections', 'accumulate_class',
           'class_arrays', 'greedy_match', 'frame_offsets',
           'merge_camera_predictions', 'camera_boxes_to_ego', 'boxes_visible_in_camera',
           'format_tables', 'save_report', 'plot_pr_curves', 'DEFAULT_RANGES', 'TP_METRICS']
