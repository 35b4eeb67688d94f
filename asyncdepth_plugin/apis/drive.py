"""A held-out drive, frame by frame: the inferencer's predictions (one JSON file per
drive), the latency per stage, and a video you can watch (drawn by
:mod:`asyncdepth_plugin.visualization.drive`).

Outputs are named after the drive (``OUT/<drive>.predictions.json``, ``OUT/<drive>.mp4``),
so several drives share a folder; ``--out`` is checked before any work
(:func:`check_drive_out_dir`): a file, a folder that cannot be written, or (``tools/infer.py``
without ``--overwrite``) a folder that holds this drive's outputs of an earlier run is
refused. Before the
first frame the drive is compared with the map's extent and time span
(:meth:`~.inferencer.AsyncDepthInferencer.check_drive`); frames that got no traversal are
counted and warned about at the end.

``tools/infer.py`` is its command line.
"""
import json
import os
import os.path as osp
import tempfile
from typing import Dict, List, Optional, Sequence, Union

import numpy as np
from mmengine.config import Config
from mmengine.logging import print_log
from tqdm import tqdm

from ..engine.config_loading import load_config
from ..utils import atomic_write
from ..visualization.drive import draw_drive_frame, write_video
from .inferencer import AsyncDepthInferencer, frame_input, jsonable_prediction

__all__ = ['run_drive', 'drive_frames', 'summarise_latency', 'check_drive_out_dir', 'drive_outputs']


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


def drive_outputs(out_dir: str, scene: str) -> Dict[str, str]:
    """The files a run of drive ``scene`` writes into ``out_dir``: ``predictions``
    (JSON) and ``video`` (MP4, or the GIF where no MP4 writer opens: ``video_gif``)."""
    base = osp.join(out_dir, scene)
    return dict(predictions=base + '.predictions.json', video=base + '.mp4',
                video_gif=base + '.gif')


def check_drive_out_dir(out_dir: str, scene: str, overwrite: bool = False,
                  still: Optional[str] = None) -> None:
    """Refuse an output folder before any work: a path that is a file, a folder that
    cannot be created or written, and one that holds this drive's outputs of an earlier
    run (unless ``overwrite``).

    Raises:
        ValueError: naming the folder and what is wrong.
    """
    if osp.exists(out_dir) and not osp.isdir(out_dir):
        raise ValueError(f'--out {out_dir} is a file, not a folder: give a folder')
    probe = osp.abspath(out_dir)
    while not osp.exists(probe):
        probe = osp.dirname(probe)
    if not osp.isdir(probe):
        raise ValueError(f'--out {out_dir}: {probe} is a file, not a folder')
    try:                                   # what a write will meet (root, read-only mounts)
        os.makedirs(out_dir, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=out_dir, prefix='.write-check.', suffix='.tmp')
        os.close(fd)
        os.remove(tmp)
    except OSError as e:
        raise ValueError(f'--out {out_dir} cannot be written ({e.strerror or e}): give a '
                         'folder you can write to') from e
    existing = [p for p in list(drive_outputs(out_dir, scene).values()) + [still]
                if p and osp.exists(p)]
    if existing and not overwrite:
        raise ValueError(f'--out {out_dir} holds the outputs of an earlier run of drive '
                         f'{scene!r} ({", ".join(sorted(existing))}): give another folder, '
                         'or --overwrite to replace them')


def run_drive(config: Union[str, Config], checkpoint: str, map_dir: Optional[str], scene: str,
              out_dir: str, baseline: Optional[Sequence] = None, camera: Optional[str] = None,
              max_frames: Optional[int] = None, fps: float = 5.0, progress: bool = True,
              device: Optional[str] = None, still: Optional[str] = None,
              score_thr: float = 0.3, max_boxes: int = 30, overwrite: bool = True) -> dict:
    """Run a drive of the config's test info file frame by frame and write
    ``out_dir/<scene>.predictions.json`` and ``out_dir/<scene>.mp4`` (or ``.gif``).

    Args:
        config (str or Config): The model's config (its test dataset names the infos).
        checkpoint (str): Its checkpoint (one of another model is refused, naming it).
        map_dir (str, optional): Traversal map (AsyncDepth configs).
        scene (str): The drive (a test-split scene name).
        out_dir (str): Where the outputs go (checked first, :func:`check_drive_out_dir`).
        baseline (tuple, optional): (config, checkpoint) of a baseline drawn beside.
        camera (str, optional): The camera drawn; defaults to the first.
        max_frames (int, optional): Stop after this many frames.
        still (str, optional): Also save the middle frame as a PNG at this path.
        score_thr (float): Boxes from this score up, in the video and in the JSON.
        max_boxes (int): At most this many drawn per model, best first.
        overwrite (bool): Replace this drive's outputs of an earlier run in ``out_dir``
            (the default, as a re-run of a study replaces them); False refuses them, as
            ``tools/infer.py`` does without ``--overwrite``.

    Returns:
        dict: ``video``, ``predictions`` (paths), ``frames``, ``frames_without_traversals``,
        ``latency`` (per stage, ms), ``baseline_latency`` when a baseline ran.
    """
    import cv2
    import mmengine
    check_drive_out_dir(out_dir, scene, overwrite, still)
    cfg = load_config(config) if isinstance(config, str) else config
    ds = cfg.test_dataloader.dataset
    ann = osp.join(ds.get('data_root', ''), ds['ann_file'])
    if not osp.isfile(ann):
        raise FileNotFoundError(f'info file {ann} (the config\'s test ann_file) not found')
    img_root = osp.join(ds.get('data_root', ''), ds.get('data_prefix', {}).get('img', ''))
    frames = drive_frames(mmengine.load(ann)['data_list'], scene)[:max_frames]
    cam = camera or next(iter(frames[0]['images']))
    if cam not in frames[0]['images']:
        raise ValueError(f'camera {cam!r} not in {sorted(frames[0]["images"])}')
    inputs = [frame_input(f, img_root) for f in frames]
    inf = AsyncDepthInferencer(cfg, checkpoint, map_dir=map_dir, device=device,
                               warn_without_traversals=False)
    inf.check_drive(inputs, drive=f'drive {scene!r}')
    base = None
    if baseline is not None:
        bcfg = load_config(baseline[0]) if isinstance(baseline[0], str) else baseline[0]
        base = AsyncDepthInferencer(bcfg, baseline[1], map_dir=map_dir, device=device)
    video, records, lat, base_lat = [], [], [], []
    for f, inp in tqdm(list(zip(frames, inputs)), disable=not progress, unit='frame',
                       desc=f'drive {scene}'):
        pred = inf(inp, return_past_points=True, score_thr=score_thr)['predictions'][0]
        bpred = base(inp, score_thr=score_thr)['predictions'][0] if base is not None else None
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
            f'{scene} t={f["timestamp"]:.1f}s traversals={pred["num_traversals"]}'))
        records.append(dict(jsonable_prediction(pred), scene=scene,
                            baseline=None if bpred is None else jsonable_prediction(bpred)))
        lat.append(pred['latency_ms'])
        if bpred is not None:
            base_lat.append(bpred['latency_ms'])
    none = sum(1 for r in records if r['num_traversals'] == 0) if inf.uses_map else 0
    if none:
        print_log(f'drive {scene!r}: {none} of {len(records)} frames had no past traversal '
                  f'from the map {map_dir}: is the map of this place (and of drives recorded '
                  'before this one)?', logger='current', level=30)
    names = drive_outputs(out_dir, scene)
    data = json.dumps(dict(scene=scene, config=str(cfg.filename), checkpoint=checkpoint,
                           map=map_dir, score_thr=score_thr, frames=records)).encode()
    atomic_write(names['predictions'], lambda fo: fo.write(data))
    path = write_video(video, names['video'], fps)
    if still:
        ok, png = cv2.imencode('.png', video[len(video) // 2])
        atomic_write(still, lambda fo: fo.write(png.tobytes()))
    out = dict(video=path, predictions=names['predictions'], frames=len(frames),
               frames_without_traversals=none, latency=summarise_latency(lat))
    if base_lat:
        out['baseline_latency'] = summarise_latency(base_lat)
    return out
