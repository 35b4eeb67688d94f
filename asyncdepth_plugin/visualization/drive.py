"""A drive you can watch: the inferencer on a held-out drive, frame by frame, as a video.

Each video frame, side by side: the camera image with the predicted boxes (green; the
baseline's in orange when a baseline runs), the same image with the past traversals'
depth overlaid (the farthest point per pixel over every traversal, coloured near = red to
far = blue; what the map gave for that pose and time), and the bird's-eye view (LiDAR
frame, x up; ground truth white, predictions green, baseline orange, the past points grey).

The video is MP4 (OpenCV's ``mp4v`` encoder) or, where OpenCV cannot open an MP4 writer,
an animated GIF (Pillow). Predictions go to one JSON file. Both are written to a temp
name and renamed.
"""
import json
import os
import os.path as osp
from typing import Dict, List, Optional, Sequence

import numpy as np
import torch
from mmdet3d.structures import LiDARInstance3DBoxes
from tqdm import tqdm

from ..ops import render_depth
from ..utils import atomic_write

__all__ = ['draw_drive_frame', 'write_video', 'run_drive', 'drive_frames', 'summarise_latency']

_GREEN, _ORANGE, _WHITE = (60, 220, 60), (0, 160, 255), (255, 255, 255)     # BGR
_EDGES = [(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4), (0, 4), (1, 5),
          (2, 6), (3, 7)]


def _corners(boxes: np.ndarray) -> np.ndarray:
    """(K, 8, 3) corners of LiDAR-frame boxes (K, 7), bottom-centre origin."""
    if len(boxes) == 0:
        return np.zeros((0, 8, 3))
    return LiDARInstance3DBoxes(torch.as_tensor(np.asarray(boxes)[:, :7],
                                                dtype=torch.float32)).corners.numpy()


def _draw_image_boxes(img, boxes, lidar2img, color):
    import cv2
    for c in _corners(boxes):
        h = np.c_[c, np.ones(8)] @ lidar2img.T
        if np.any(h[:, 2] < 0.5):
            continue
        uv = (h[:, :2] / h[:, 2:3]).round().astype(int)
        for a, b in _EDGES:
            cv2.line(img, tuple(uv[a]), tuple(uv[b]), color, 1, cv2.LINE_AA)


def _depth_overlay(img, points, lidar2img):
    import cv2
    h, w = img.shape[:2]
    out = img.copy()
    if points is None or not len(points):
        return out
    depth = render_depth(torch.as_tensor(points, dtype=torch.float32),
                         torch.as_tensor(lidar2img[None], dtype=torch.float32), (h, w))[0]
    d = depth.numpy()
    valid = d > 0
    if valid.any():
        scaled = np.clip(d / 60.0 * 255, 0, 255).astype(np.uint8)
        colour = cv2.applyColorMap(255 - scaled, cv2.COLORMAP_JET)
        out[valid] = colour[valid]
    return out


def _bev(size, boxes_by_colour, points, extent=50.0):
    import cv2
    canvas = np.zeros((size, size, 3), np.uint8)
    scale = size / (2 * extent)

    def px(xy):        # LiDAR x forward = up, y left = left
        return np.stack([size / 2 - xy[..., 1] * scale, size / 2 - xy[..., 0] * scale], -1)
    if points is not None and len(points):
        p = px(points[:, :2]).astype(int)
        ok = (p >= 0).all(1) & (p < size).all(1)
        canvas[p[ok, 1], p[ok, 0]] = (90, 90, 90)
    for colour, boxes in boxes_by_colour:
        for c in _corners(boxes):
            poly = px(c[[0, 3, 7, 4], :2]).round().astype(np.int32)
            cv2.polylines(canvas, [poly], True, colour, 1, cv2.LINE_AA)
    cv2.drawMarker(canvas, (size // 2, size // 2), (255, 255, 0), cv2.MARKER_TRIANGLE_UP, 8)
    return canvas


def draw_drive_frame(img: np.ndarray, lidar2img: np.ndarray, pred_boxes: np.ndarray,
                     gt_boxes: np.ndarray, past_points: Optional[np.ndarray] = None,
                     baseline_boxes: Optional[np.ndarray] = None,
                     caption: str = '') -> np.ndarray:
    """One video frame (BGR uint8): image with boxes | past depth overlay | BEV.

    Args:
        img (np.ndarray): (H, W, 3) BGR camera image.
        lidar2img (np.ndarray): (4, 4) LiDAR frame -> that image's pixels.
        pred_boxes, gt_boxes, baseline_boxes (np.ndarray): (K, 7) LiDAR-frame boxes.
        past_points (np.ndarray, optional): (P, 3) past points, current LiDAR frame.
        caption (str): Text drawn at the top left.
    """
    import cv2
    scale = max(1, int(round(240 / img.shape[0])))       # small SynthTown images: enlarge
    if scale > 1:
        img = cv2.resize(img, None, fx=scale, fy=scale, interpolation=cv2.INTER_NEAREST)
        lidar2img = np.diag([scale, scale, 1.0, 1.0]) @ lidar2img
    left = img.copy()
    if baseline_boxes is not None:
        _draw_image_boxes(left, baseline_boxes, lidar2img, _ORANGE)
    _draw_image_boxes(left, pred_boxes, lidar2img, _GREEN)
    middle = _depth_overlay(img, past_points, lidar2img)
    h = img.shape[0]
    layers = [(_WHITE, gt_boxes)]
    if baseline_boxes is not None:
        layers.append((_ORANGE, baseline_boxes))
    layers.append((_GREEN, pred_boxes))
    right = _bev(h, layers, past_points)
    frame = np.concatenate([left, middle, right], 1)
    if caption:
        cv2.putText(frame, caption, (4, 12), cv2.FONT_HERSHEY_SIMPLEX, 0.35, _WHITE, 1,
                    cv2.LINE_AA)
    return frame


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


def drive_frames(infos: List[dict], scene: str) -> List[dict]:
    """The info-file frames of drive ``scene`` in time order (error naming the known
    drives when absent)."""
    frames = sorted((f for f in infos if f.get('scene') == scene), key=lambda f: f['timestamp'])
    if not frames:
        known = sorted({f.get('scene') for f in infos})
        raise ValueError(f'drive {scene!r} is not in the info file; its drives: {known}')
    return frames


def summarise_latency(per_frame: List[Dict[str, float]]) -> Dict[str, Dict[str, float]]:
    """Per stage: mean, p50 and p95 in ms over the frames."""
    stages = sorted({k for f in per_frame for k in f})
    return {s: dict(mean=float(np.mean([f.get(s, 0.0) for f in per_frame])),
                    p50=float(np.percentile([f.get(s, 0.0) for f in per_frame], 50)),
                    p95=float(np.percentile([f.get(s, 0.0) for f in per_frame], 95)))
            for s in stages}


def _drawn(scores: np.ndarray, thr: float, top: int) -> np.ndarray:
    order = np.argsort(-scores, kind='stable')
    return order[scores[order] >= thr][:top]


def _jsonable(pred: dict) -> dict:
    out = {}
    for k, v in pred.items():
        if k == 'past_points':
            continue
        out[k] = v.tolist() if isinstance(v, np.ndarray) else v
    return out


def run_drive(config, checkpoint: str, map_dir: Optional[str], scene: str, out_dir: str,
              baseline: Optional[Sequence] = None, camera: Optional[str] = None,
              max_frames: Optional[int] = None, fps: float = 5.0, progress: bool = True,
              device: Optional[str] = None, still: Optional[str] = None,
              score_thr: float = 0.3, max_boxes: int = 30) -> dict:
    """Run a drive of the config's test info file frame by frame and write
    ``out_dir/predictions.json`` and ``out_dir/<scene>.mp4`` (or ``.gif``).

    Args:
        config (str or Config): The model's config (its test dataset names the infos).
        checkpoint (str): Its checkpoint.
        map_dir (str, optional): Traversal map (AsyncDepth configs).
        scene (str): The drive (a test-split scene name).
        out_dir (str): Where the outputs go.
        baseline (tuple, optional): (config, checkpoint) of a baseline drawn beside.
        camera (str, optional): The camera drawn; defaults to the first.
        max_frames (int, optional): Stop after this many frames.
        still (str, optional): Also save the middle frame as a PNG at this path.
        score_thr (float): Boxes drawn from this score up (the JSON keeps them all).
        max_boxes (int): At most this many drawn per model, best first.

    Returns:
        dict: ``video``, ``predictions`` (paths), ``frames``, ``latency`` (per stage, ms),
        ``baseline_latency`` when a baseline ran.
    """
    import cv2
    import mmengine

    from ..apis import AsyncDepthInferencer, frame_input
    from ..engine.launch import load_config
    cfg = load_config(config) if isinstance(config, str) else config
    ds = cfg.test_dataloader.dataset
    ann = osp.join(ds.get('data_root', ''), ds['ann_file'])
    if not osp.isfile(ann):
        raise FileNotFoundError(f'info file {ann} (the config\'s test ann_file) not found')
    img_root = osp.join(ds.get('data_root', ''), ds.get('data_prefix', {}).get('img', ''))
    frames = drive_frames(mmengine.load(ann)['data_list'], scene)[:max_frames]
    inf = AsyncDepthInferencer(cfg, checkpoint, map_dir=map_dir, device=device)
    base = None
    if baseline is not None:
        bcfg = load_config(baseline[0]) if isinstance(baseline[0], str) else baseline[0]
        base = AsyncDepthInferencer(bcfg, baseline[1], map_dir=map_dir, device=device)
    cam = camera or next(iter(frames[0]['images']))
    if cam not in frames[0]['images']:
        raise ValueError(f'camera {cam!r} not in {sorted(frames[0]["images"])}')
    video, records, lat, base_lat = [], [], [], []
    for f in tqdm(frames, disable=not progress, unit='frame', desc=f'drive {scene}'):
        inp = frame_input(f, img_root)
        pred = inf(inp, return_past_points=True)['predictions'][0]
        bpred = base(inp)['predictions'][0] if base is not None else None
        img = cv2.imread(inp['images'][cam]['img_path'])
        if img is None:
            raise FileNotFoundError(f'image {inp["images"][cam]["img_path"]} unreadable')
        k = np.eye(4)
        k[:3, :3] = np.asarray(f['images'][cam]['cam2img'])[:3, :3]
        l2i = k @ np.asarray(f['images'][cam]['lidar2cam'])
        gt = np.array([i['bbox_3d'] for i in f.get('instances', [])]).reshape(-1, 7)
        keep = _drawn(pred['scores_3d'], score_thr, max_boxes)
        bkeep = None if bpred is None else _drawn(bpred['scores_3d'], score_thr, max_boxes)
        video.append(draw_drive_frame(
            img, l2i, pred['bboxes_3d_lidar'][keep], gt, pred.get('past_points'),
            None if bpred is None else bpred['bboxes_3d_lidar'][bkeep],
            f'{scene} t={f["timestamp"]:.1f}s traversals={len(pred["traversals"])}'))
        records.append(dict(_jsonable(pred), scene=scene,
                            baseline=None if bpred is None else _jsonable(bpred)))
        lat.append(pred['latency_ms'])
        if bpred is not None:
            base_lat.append(bpred['latency_ms'])
    os.makedirs(out_dir, exist_ok=True)
    pred_path = osp.join(out_dir, 'predictions.json')
    data = json.dumps(dict(scene=scene, config=str(cfg.filename), checkpoint=checkpoint,
                           map=map_dir, frames=records)).encode()
    atomic_write(pred_path, lambda fo: fo.write(data))
    path = write_video(video, osp.join(out_dir, f'{scene}.mp4'), fps)
    if still:
        ok, png = cv2.imencode('.png', video[len(video) // 2])
        atomic_write(still, lambda fo: fo.write(png.tobytes()))
    out = dict(video=path, predictions=pred_path, frames=len(frames),
               latency=summarise_latency(lat))
    if base_lat:
        out['baseline_latency'] = summarise_latency(base_lat)
    return out
