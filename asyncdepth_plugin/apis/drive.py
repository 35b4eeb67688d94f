"""A held-out drive, frame by frame: the inferencer's predictions (one JSON file), the
latency per stage, and a video you can watch (drawn by
:mod:`asyncdepth_plugin.visualization.drive`).

``tools/infer.py`` is its command line.
"""
import json
import os
import os.path as osp
from typing import Dict, List, Optional, Sequence, Union

import numpy as np
from mmengine.config import Config
from tqdm import tqdm

from ..engine.config_loading import load_config
from ..utils import atomic_write
from ..visualization.drive import draw_drive_frame, write_video
from .inferencer import AsyncDepthInferencer, frame_input

__all__ = ['run_drive', 'drive_frames', 'summarise_latency']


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
    """Indices of the boxes drawn: at most ``top``, best first, scores from ``thr`` up."""
    order = np.argsort(-scores, kind='stable')
    return order[scores[order] >= thr][:top]


def _jsonable(pred: dict) -> dict:
    """A prediction as JSON takes it (arrays as lists; the past points left out)."""
    out = {}
    for k, v in pred.items():
        if k == 'past_points':
            continue
        out[k] = v.tolist() if isinstance(v, np.ndarray) else v
    return out


def run_drive(config: Union[str, Config], checkpoint: str, map_dir: Optional[str], scene: str,
              out_dir: str, baseline: Optional[Sequence] = None, camera: Optional[str] = None,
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
        gt = np.array([i['bbox_3d'] for i in f.get('instances', [])]).reshape(-1, 7)
        keep = _drawn(pred['scores_3d'], score_thr, max_boxes)
        bkeep = None if bpred is None else _drawn(bpred['scores_3d'], score_thr, max_boxes)
        video.append(draw_drive_frame(
            img, np.asarray(f['images'][cam]['cam2img']),
            np.asarray(f['images'][cam]['lidar2cam']), pred['bboxes_3d_lidar'][keep], gt,
            pred.get('past_points'),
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
