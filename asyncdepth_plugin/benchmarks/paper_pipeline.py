"""Benchmark of the paper-size training data pipelines, per data-loader worker.

A GPU user needs it before renting GPUs: how long one data-loader worker takes to make one
training sample of the paper configs, how much memory it needs, and so how many workers a
GPU needs to keep up with its training step.

The sample is synthesised at the real datasets' sizes and written to a temporary folder in
the layout ``tools/create_data.py lyft`` writes (an info file, six 1224 x 1024 JPEG
camera images, a 5-column LiDAR sweep, a traversal store with five traversals of three
frames of about 70 k points each: :func:`~.samples.lyft_sized_sample`), so that the
paper config's OWN training pipeline runs on it, through its dataset class, unchanged:

- Lift-Splat + AsyncDepth (Lyft): six images loaded and augmented to 384 x 800
  (RandomImageAug3D), the current sweep, 5 x 3 past frames decoded and moved into the
  current frame, the 3D scene augmentation, the range filter and the rendering of 6 x 5
  depth maps;
- FCOS3D + AsyncDepth (Lyft): one camera at 1224 x 1024, the same past frames, the flip,
  5 full-resolution depth maps.

Each variant runs in a fresh (spawned) process with one torch thread, as a data-loader
worker does: the time per sample (median over ``samples`` draws after a warm-up; the past
frames decoded every time, ``cache_mb=0``, and again with every frame a cache hit), the
worker's resident memory before the first sample and its peak after, and the bytes of
one packed sample (what goes through the loader's shared-memory queue).
"""
import copy
import math
import multiprocessing
import os
import os.path as osp
import pickle
import resource
import time
from typing import Dict, Optional, Sequence

import numpy as np

from .samples import lyft_sized_sample, ring_camera_calibration
from .timing import resident_mb

__all__ = ['bench_paper_pipeline', 'write_paper_sample', 'workers_needed', 'estimated_step_ms',
           'paper_pipeline_report', 'PAPER_SETUPS']

LYFT_CAMERAS = ('CAM_FRONT', 'CAM_FRONT_RIGHT', 'CAM_BACK_RIGHT', 'CAM_BACK', 'CAM_BACK_LEFT',
                'CAM_FRONT_LEFT')
RAW_HW = (1024, 1224)                    # Lyft's cameras (the 1920-wide cars are dropped)
# the paper's training setups: samples per GPU of each detector
PAPER_SETUPS = {'lss': dict(samples_per_gpu=2, gpus=4), 'fcos3d': dict(samples_per_gpu=4,
                                                                       gpus=4)}
# the paper's one timing: the whole AsyncDepth model's inference, ms per sample
PAPER_INFERENCE_MS = 70.78


def workers_needed(sample_ms: float, samples_per_gpu: int, step_ms: float) -> int:
    """Data-loader workers one GPU needs so that loading keeps up with training: a batch
    of ``samples_per_gpu`` samples is made by one worker while the GPU runs, so
    ``ceil(samples_per_gpu * sample_ms / step_ms)`` workers hide the loading."""
    if step_ms <= 0 or sample_ms < 0:
        raise ValueError(f'step_ms must be > 0 and sample_ms >= 0, got {step_ms}, {sample_ms}')
    return max(1, math.ceil(samples_per_gpu * sample_ms / step_ms))


def _image(rng: np.random.Generator, hw) -> np.ndarray:
    """A photo-like 8-bit image: smooth shading, edges and sensor noise (JPEG-coded like
    a camera frame, not like white noise)."""
    import cv2
    h, w = hw
    low = rng.uniform(40, 215, (h // 32, w // 32, 3)).astype(np.float32)
    img = cv2.resize(low, (w, h), interpolation=cv2.INTER_CUBIC)
    for _ in range(40):                                           # objects: hard edges
        x0, y0 = rng.integers(0, w - 40), rng.integers(0, h - 40)
        cv2.rectangle(img, (int(x0), int(y0)), (int(x0 + rng.integers(20, 200)),
                                                int(y0 + rng.integers(20, 200))),
                      tuple(float(c) for c in rng.uniform(0, 255, 3)), -1)
    img += rng.normal(0.0, 4.0, img.shape).astype(np.float32)
    return np.clip(img, 0, 255).astype(np.uint8)


def _cam_instances(boxes: np.ndarray, lidar2cam: np.ndarray, cam2img: np.ndarray,
                   hw) -> list:
    from ..structures import image_extent, lidar_boxes_to_camera, project_to_image
    cam = lidar_boxes_to_camera(boxes, lidar2cam)
    corners, centres = cam.corners.numpy(), cam.gravity_center.numpy()
    c2d, _ = project_to_image(centres, cam2img)
    out = []
    for i in range(len(cam)):
        inside = 0 <= c2d[i, 0] < hw[1] and 0 <= c2d[i, 1] < hw[0]
        if centres[i, 2] <= 0.5 or (corners[i, :, 2] <= 0.1).any() or not inside:
            continue
        out.append(dict(bbox=[float(v) for v in image_extent(corners[i], cam2img, hw)],
                        bbox_label=0, bbox_3d=cam.tensor[i].tolist(), bbox_label_3d=0,
                        center_2d=[float(c2d[i, 0]), float(c2d[i, 1])],
                        depth=float(centres[i, 2]), attr_label=0, velocity=[0.0, 0.0],
                        num_lidar_pts=50))
    return out


def write_paper_sample(out_dir: str, traversals: int = 5,
                       offsets: Sequence[float] = (-20.0, 0.0, 20.0), seed: int = 0) -> str:
    """Write one Lyft-sized frame in the prepared layout; returns the info file's path
    (``data_root`` = ``out_dir``, the sensor paths relative to it).

    Six ring cameras at 1224 x 1024 (JPEG), a 5-column sweep of about 70 k points, cars
    around the car, and ``traversals`` past traversals of ``len(offsets)`` frames each in
    the traversal store (``out_dir/prepared/traversal_store``).
    """
    import cv2

    from ..datasets.traversals.store import write_frame
    from ..utils import atomic_write
    rng = np.random.default_rng(seed)
    cam2img, lidar2cam = ring_camera_calibration(RAW_HW)
    os.makedirs(osp.join(out_dir, 'images'), exist_ok=True)
    os.makedirs(osp.join(out_dir, 'prepared'), exist_ok=True)
    scan = lyft_sized_sample(traversals=1, offsets=(0.0, ), seed=seed + 1000)
    cols = np.concatenate([scan, rng.uniform(0, 100, (len(scan), 1)),
                           np.zeros((len(scan), 1))], 1).astype(np.float32)
    atomic_write(osp.join(out_dir, 'lidar.bin'), lambda f: f.write(cols.tobytes()))
    store = osp.join(out_dir, 'prepared', 'traversal_store')
    past = []
    for t in range(traversals):
        tokens = []
        for k, off in enumerate(offsets):
            tok = f'{t:02x}{k:02x}' + '0' * 28
            pts = lyft_sized_sample(traversals=1, offsets=(off, ), seed=seed + 10 * t + k)
            write_frame(store, tok, pts, np.eye(4))
            tokens.append(tok)
        past.append(dict(scene=f'past-{t}', distance=0.5 * t, frames=tokens,
                         timestamps=[float(t)] * len(offsets)))
    boxes = np.array([[x, y, -1.8, 4.5, 1.9, 1.6, yaw] for x, y, yaw in (
        (12, 0, 0.1), (20, 4, 0.0), (-15, 2, 3.1), (6, -9, 1.5), (-8, -14, 0.4),
        (30, -12, 0.2), (9, 18, -1.4), (-25, -3, 3.0))], np.float64)
    info = dict(token='paper-size', sample_idx=0, timestamp=0.0, ego2global=np.eye(4).tolist(),
                lidar_points=dict(lidar_path='lidar.bin', num_pts_feats=5,
                                  lidar2ego=np.eye(4).tolist(), sample_data_token='lidar'),
                instances=[dict(bbox_3d=b.tolist(), bbox_label_3d=0, bbox_label=0,
                                num_lidar_pts=50, velocity=[0.0, 0.0]) for b in boxes],
                images={}, cam_instances={}, past_traversals=past, scene='now')
    for i, cam in enumerate(LYFT_CAMERAS):
        path = osp.join('images', f'{cam}.jpg')
        ok, buf = cv2.imencode('.jpg', _image(rng, RAW_HW), [cv2.IMWRITE_JPEG_QUALITY, 90])
        assert ok
        atomic_write(osp.join(out_dir, path), lambda f, b=buf: f.write(b.tobytes()))
        info['images'][cam] = dict(img_path=path, cam2img=cam2img[i].tolist(),
                                   lidar2cam=lidar2cam[i].tolist(),
                                   cam2ego=np.linalg.inv(lidar2cam[i]).tolist(),
                                   height=RAW_HW[0], width=RAW_HW[1])
        info['cam_instances'][cam] = _cam_instances(boxes, lidar2cam[i], cam2img[i], RAW_HW)
    meta = dict(classes=['car', 'truck', 'bus', 'bicycle', 'pedestrian'], dataset='lyft',
                split='train', cameras=list(LYFT_CAMERAS), offsets=list(offsets),
                store_dir='traversal_store', store_step=0.01, num_pts_feats=5,
                info_version='asyncdepth-1', source='synthtown', history='any', scenes=['now'])
    ann = osp.join(out_dir, 'prepared', 'lyft_infos_train.pkl')
    data = pickle.dumps(dict(metainfo=meta, data_list=[info]))
    atomic_write(ann, lambda f: f.write(data))
    return ann


def _packed_bytes(sample: dict) -> int:
    import torch
    total = 0
    stack = [sample]
    while stack:
        x = stack.pop()
        if isinstance(x, torch.Tensor):
            total += x.element_size() * x.numel()
        elif isinstance(x, np.ndarray):
            total += x.nbytes
        elif isinstance(x, dict):
            stack.extend(x.values())
        elif isinstance(x, (list, tuple)):
            stack.extend(x)
        elif hasattr(x, 'to_dict'):
            stack.extend(x.to_dict().values())
        elif hasattr(x, 'tensor'):
            stack.append(x.tensor)
    return total


def _worker(config: str, data_root: str, ann_file: str, samples: int, cache: bool) -> Dict:
    """One worker of :func:`bench_paper_pipeline`, in its own process."""
    import warnings
    warnings.filterwarnings('ignore', message='pkg_resources is deprecated')
    import torch
    from mmdet3d.registry import DATASETS
    from mmdet3d.utils import register_all_modules
    from mmengine.config import Config
    from mmengine.logging import MMLogger

    import asyncdepth_plugin  # noqa: F401
    register_all_modules(init_default_scope=True)
    MMLogger.get_current_instance().setLevel('ERROR')
    torch.set_num_threads(1)
    cfg = Config.fromfile(config)
    ds_cfg = copy.deepcopy(cfg.train_dataloader.dataset)
    ds_cfg.update(data_root=data_root, ann_file=ann_file,
                  data_prefix=dict(pts='', img=''))
    for t in ds_cfg.pipeline:
        if t['type'] == 'LoadPastTraversals':
            t['cache_mb'] = 4096 if cache else 0
    ds = DATASETS.build(ds_cfg)
    np.random.seed(0)
    first = ds[0]                                          # warm-up (and the cache filled)
    idle_mb = resident_mb()
    times = []
    for _ in range(samples):
        start = time.perf_counter()
        ds[0]
        times.append(time.perf_counter() - start)
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    inputs = first['inputs']
    return dict(ms=1000 * float(np.median(times)), ms_mean=1000 * float(np.mean(times)),
                ms_min=1000 * float(np.min(times)),
                idle_mb=idle_mb, peak_mb=peak_mb, packed_mb=_packed_bytes(inputs) / 2**20,
                images=tuple(inputs['img'].shape),
                depth=tuple(inputs['past_depth'].shape) if 'past_depth' in inputs else None,
                samples=samples, dataset_samples=len(ds))


def bench_paper_pipeline(configs: Dict[str, str], samples: int = 10,
                         work_dir: Optional[str] = None) -> Dict[str, Dict]:
    """Time and memory per sample of each paper config's training pipeline, per worker.

    Args:
        configs (dict): name (a key of :data:`PAPER_SETUPS`: 'lss', 'fcos3d') -> config
            path of an AsyncDepth paper config.
        samples (int): Timed samples per variant (after one warm-up sample).
        work_dir (str, optional): Where the synthetic sample is written (a temporary
            folder by default, removed after).

    Returns:
        dict: per name, ``decode`` (cache off) and ``cached`` (every past frame a cache
        hit) results of the worker (``ms`` median, ``ms_mean``, ``ms_min``, ``idle_mb``,
        ``peak_mb``, ``packed_mb``, the packed ``images`` / ``depth`` shapes), and the
        sample's ``jpeg_kb`` (mean camera image).
    """
    import tempfile
    tmp = None
    if work_dir is None:
        tmp = tempfile.TemporaryDirectory()
        work_dir = tmp.name
    try:
        ann = write_paper_sample(work_dir)
        jpgs = [osp.getsize(osp.join(work_dir, 'images', f'{c}.jpg')) for c in LYFT_CAMERAS]
        ctx = multiprocessing.get_context('spawn')
        out = {}
        for name, config in configs.items():
            res = dict(jpeg_kb=float(np.mean(jpgs)) / 1024)
            for variant, cache in (('decode', False), ('cached', True)):
                with ctx.Pool(1) as pool:
                    res[variant] = pool.apply(_worker, (config, work_dir + '/', ann, samples,
                                                        cache))
            out[name] = res
        return out
    finally:
        if tmp is not None:
            tmp.cleanup()


def estimated_step_ms(name: str) -> float:
    """The training step the paper's setup allows for ``name``, estimated from its one
    timing (no training time is published): forward and backward take about three
    forwards, so ``3 x 70.78 ms x samples per GPU``."""
    return 3.0 * PAPER_INFERENCE_MS * PAPER_SETUPS[name]['samples_per_gpu']


DESCRIPTIONS = {
    'lss': 'Lift-Splat + AsyncDepth (Lyft): six 1224 x 1024 JPEGs -> 384 x 800, 5 x 3 past '
           'frames, 3D augmentation, range filter, 6 x 5 depth maps',
    'fcos3d': 'FCOS3D + AsyncDepth (Lyft): one 1224 x 1024 JPEG, 5 x 3 past frames, flip, '
              '5 full-resolution depth maps'}


def paper_pipeline_report(results: Dict[str, Dict],
                          step_ms: Optional[Sequence[float]] = None,
                          prefetch_factor: int = 2) -> list:
    """The lines ``tools/benchmark.py`` prints for :func:`bench_paper_pipeline`'s result:
    per detector the worker's time and memory per sample and the workers per GPU at each
    step time (``step_ms``; default :func:`estimated_step_ms`), decoding every past frame.
    """
    lines = []
    for name, res in results.items():
        setup = PAPER_SETUPS[name]
        spg = setup['samples_per_gpu']
        d = res['decode']
        lines.append(f"paper-size training pipeline, {DESCRIPTIONS.get(name, name)}; one "
                     f"worker, 1 thread, median of {d['samples']} samples (camera JPEGs "
                     f"{res['jpeg_kb']:.0f} kB):")
        for key, label in (('decode', 'past frames decoded'), ('cached', 'past frames cached')):
            r = res[key]
            lines.append(f"  {label + ':':22s} {r['ms']:7.1f} ms per sample (min "
                         f"{r['ms_min']:.1f}, mean {r.get('ms_mean', r['ms']):.1f}); worker "
                         f"resident {r['idle_mb']:.0f} MB idle, peak {r['peak_mb']:.0f} MB "
                         f"(+{r['peak_mb'] - r['idle_mb']:.0f} MB)")
        queue = prefetch_factor * spg * d['packed_mb']
        lines.append(f"  one packed sample {d['packed_mb']:.1f} MB (images {d['images']}, "
                     f"depth maps {d['depth']}); the loader's queue per worker (prefetch "
                     f"{prefetch_factor} x {spg} samples): {queue:.0f} MB of shared memory")
        steps = list(step_ms) if step_ms else [estimated_step_ms(name)]
        for s in steps:
            n = workers_needed(d['ms'], spg, s)
            lines.append(f"  step {s:.0f} ms ({spg} samples per GPU): {n} worker(s) per GPU "
                         f"({spg * d['ms'] / s:.2f} busy); x {setup['gpus']} GPUs = "
                         f"{n * setup['gpus']} CPU cores for loading")
    return lines
