"""A drive you can watch, drawn: the frames and the video of
:func:`~asyncdepth_plugin.apis.run_drive` (which runs the inferencer on a held-out drive).

Each video frame is the picture of the plugin's visualizer
(:class:`~.visualizer.AsyncDepthLocalVisualizer`), side by side: the camera image with
the predicted boxes (green; the baseline's in orange when a baseline runs; ground truth
white), the same image with the past traversals' points drawn by depth (near red, far
blue; what the map gave for that pose and time) and the bird's-eye view (camera frame, the
ego at the bottom centre; the past points grey).

The video is MP4 (OpenCV's ``mp4v`` encoder) or, where OpenCV cannot open an MP4 writer,
an animated GIF (Pillow), written to a temp name and renamed.
"""
import os
import os.path as osp
from typing import Optional, Sequence

import numpy as np
import torch
from mmdet3d.structures import Box3DMode, CameraInstance3DBoxes, LiDARInstance3DBoxes

from ..utils import atomic_write
from .visualizer import AsyncDepthLocalVisualizer

__all__ = ['draw_drive_frame', 'write_video', 'drive_visualizer']

_GREEN, _ORANGE, _WHITE = (60, 220, 60), (255, 160, 0), (255, 255, 255)     # RGB
_NAME = 'asyncdepth_drive'


def drive_visualizer() -> AsyncDepthLocalVisualizer:
    """The visualizer that draws drive frames (one instance per process)."""
    if AsyncDepthLocalVisualizer.check_instance_created(_NAME):
        return AsyncDepthLocalVisualizer.get_instance(_NAME)
    return AsyncDepthLocalVisualizer.get_instance(_NAME)


def _camera_boxes(boxes: Optional[np.ndarray], lidar2cam: np.ndarray) -> CameraInstance3DBoxes:
    """LiDAR-frame boxes (K, 7) moved into the camera frame."""
    b = np.zeros((0, 7)) if boxes is None else np.asarray(boxes, np.float32).reshape(-1, 7)
    lid = LiDARInstance3DBoxes(torch.as_tensor(b, dtype=torch.float32))
    return lid.convert_to(Box3DMode.CAM, rt_mat=torch.as_tensor(np.asarray(lidar2cam),
                                                                dtype=torch.float32))


def draw_drive_frame(img: np.ndarray, cam2img: np.ndarray, lidar2cam: np.ndarray,
                     pred_boxes: np.ndarray, gt_boxes: np.ndarray,
                     past_points: Optional[np.ndarray] = None,
                     baseline_boxes: Optional[np.ndarray] = None,
                     caption: str = '',
                     visualizer: Optional[AsyncDepthLocalVisualizer] = None) -> np.ndarray:
    """One video frame (BGR uint8): image with boxes | past depth | BEV.

    Args:
        img (np.ndarray): (H, W, 3) BGR camera image.
        cam2img (np.ndarray): (3, 3) / (4, 4) intrinsics of that image.
        lidar2cam (np.ndarray): (4, 4) LiDAR frame -> that camera.
        pred_boxes, gt_boxes, baseline_boxes (np.ndarray): (K, 7) LiDAR-frame boxes.
        past_points (np.ndarray, optional): (P, 3) past points, current LiDAR frame.
        caption (str): Text drawn at the bottom left (the drive, the time, the number of
            traversals the frame used).
        visualizer (AsyncDepthLocalVisualizer, optional): Defaults to
            :func:`drive_visualizer`.
    """
    vis = visualizer or drive_visualizer()
    layers = [(_camera_boxes(gt_boxes, lidar2cam), _WHITE)]
    if baseline_boxes is not None:
        layers.append((_camera_boxes(baseline_boxes, lidar2cam), _ORANGE))
    layers.append((_camera_boxes(pred_boxes, lidar2cam), _GREEN))
    rgb = np.ascontiguousarray(np.asarray(img)[..., ::-1])
    drawn = vis.draw_panels(rgb, cam2img, layers, past_points=past_points,
                            lidar2cam=lidar2cam, caption=caption,
                            depth_caption='past traversals (map)')
    return np.ascontiguousarray(drawn[..., ::-1])


def write_video(frames: Sequence[np.ndarray], path: str, fps: float = 5.0) -> str:
    """MP4 at ``path`` (suffix .mp4) when OpenCV's mp4v writer opens, else a GIF next to
    it (suffix .gif); written to a temp name and renamed. Returns the path written."""
    import cv2
    if not frames:
        raise ValueError(f'no frames to write to {path}')
    h, w = frames[0].shape[:2]
    base = osp.splitext(path)[0]
    d = osp.dirname(osp.abspath(path))
    os.makedirs(d, exist_ok=True)
    tmp = osp.join(d, f'.{osp.basename(base)}.partial.mp4')
    writer = cv2.VideoWriter(tmp, cv2.VideoWriter_fourcc(*'mp4v'), fps, (w, h))
    if writer.isOpened():
        try:
            for f in frames:
                writer.write(np.ascontiguousarray(f))
        finally:
            writer.release()
        if osp.getsize(tmp) > 0:
            os.replace(tmp, base + '.mp4')
            return base + '.mp4'
    if osp.exists(tmp):
        os.remove(tmp)
    from PIL import Image
    images = [Image.fromarray(f[..., ::-1]) for f in frames]
    atomic_write(base + '.gif', lambda fo: images[0].save(
        fo, format='GIF', save_all=True, append_images=images[1:],
        duration=int(1000 / fps), loop=0))
    return base + '.gif'


def __getattr__(name: str):
    # run_drive lived here before it moved to the APIs (projects import it from here)
    if name == 'run_drive':
        from ..apis.drive import run_drive
        return run_drive
    raise AttributeError(f'module {__name__!r} has no attribute {name!r}')
