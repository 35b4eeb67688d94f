"""Inference on new drives: :class:`AsyncDepthInferencer` (mmdet3d's inferencer
conventions) with past LiDAR from a traversal map."""
from .inferencer import AsyncDepthInferencer, frame_input

__all__ = ['AsyncDepthInferencer', 'frame_input']
