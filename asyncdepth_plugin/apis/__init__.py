"""Inference on new drives: :class:`AsyncDepthInferencer` (an mmdet3d
``Base3DInferencer``, in mmdet3d's ``INFERENCERS`` as ``'asyncdepth-det3d'``) with past
LiDAR from a traversal map, and :func:`run_drive`, a held-out
drive frame by frame (predictions, latency and a video; ``tools/infer.py``)."""
from .drive import check_drive_out_dir, drive_frames, drive_outputs, run_drive, summarise_latency
from .inferencer import AsyncDepthInferencer, check_frame, frame_input

__all__ = ['AsyncDepthInferencer', 'frame_input', 'check_frame', 'run_drive', 'drive_frames',
           'drive_outputs', 'check_drive_out_dir', 'summarise_latency']
