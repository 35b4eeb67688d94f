"""Benchmarks printed by tools/benchmark.py: ratios against references run in the same process.

- ``render``: ``ops.render_depth`` on a Lyft-sized sample (6 cameras at 384 x 800, 5
  traversals x 3 frames, about 1 M points) on one CPU thread, against a straightforward
  numpy z-buffer (``np.maximum.at``) with the same rule; outputs must be identical. The
  sample is timed twice: in scan order (as a spinning LiDAR writes its points, which the
  renderer's culling relies on) and shuffled.
- ``featurizer``: forward latency and peak memory with and without the AsyncDepth branch,
  same input, each variant in a fresh process.
- ``pipeline``: samples/s of the SynthTown training pipelines (baseline; AsyncDepth with
  and without the decoded-frame cache) against one training step, on a prepared world.
- ``bev_pool``: ``ops.bev_pool`` (pure torch ``index_add_``) against the sort +
  cumulative-sum algorithm of BEVFusion's ``bev_pool`` (:func:`sort_cumsum_pool`) and a
  per-point Python loop (``ops.bev_pool_reference``, timed on a subset), in frustum
  points per second, at the SynthTown and the paper sizes; the outputs are compared.
- ``lss``: Lift-Splat forward latency and peak memory with and without the AsyncDepth
  branch (six ring cameras), each variant in a fresh process.
- ``map``: the traversal map (``datasets/traversals/map.py``) on synthesised drives
  (parallel roads, drives on different days, a spinning-LiDAR-like cloud per keyframe):
  build and append throughput, query latency p50 / p95 (frame selection alone, and with
  the points decoded), and bytes per km per traversal; with a prepared SynthTown world,
  the same bytes figure for its test drives against its traversal store.
"""
import copy
import multiprocessing
import resource
import time
from typing import Tuple

import numpy as np
import torch

from asyncdepth_plugin.ops import render_depth

__all__ = ['lyft_sized_sample', 'ring_cameras', 'numpy_zbuffer', 'bench_render',
           'bench_render_chunks', 'bench_featurizer', 'bench_pipeline', 'bench_bev_pool',
           'sort_cumsum_pool', 'bench_lss', 'bench_map', 'synthetic_drives']


def ring_camera_calibration(hw=(384, 800)):
    """(cam2img, lidar2cam): two (6, 4, 4) float64 stacks of six ring cameras (Lyft-like:
    0, +-55, +-110, 180 degrees of yaw, about 70 degrees of horizontal field of view) at
    the LiDAR origin."""
    h, w = hw
    k = np.array([[0.72 * w, 0, w / 2, 0], [0, 0.72 * w, 0.55 * h, 0], [0, 0, 1, 0],
                  [0, 0, 0, 1.0]])
    axes = np.array([[0, -1, 0, 0], [0, 0, -1, 0], [1, 0, 0, 0], [0, 0, 0, 1.0]])
    l2c = []
    for yaw in np.deg2rad([0, -55, -110, 180, 110, 55]):
        c, s = np.cos(-yaw), np.sin(-yaw)
        rz = np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
        l2c.append(axes @ rz)
    return np.stack([k] * 6), np.stack(l2c)


def ring_cameras(hw=(384, 800)):
    """(6, 4, 4) float32 lidar2img of the six ring cameras of
    :func:`ring_camera_calibration`."""
    k, l2c = ring_camera_calibration(hw)
    return (k @ l2c).astype(np.float32)


def lyft_sized_sample(traversals=5, offsets=(-20.0, 0.0, 20.0), beams=64, columns=1100,
                      seed=0):
    """Past points of one Lyft-sized sample, (P, 3) float32 in the current LiDAR frame.

    Each of ``traversals`` x ``len(offsets)`` frames is a spinning-LiDAR sweep in scan
    order (column by column, every beam per column) taken ``offset`` metres along the
    road from the current pose, with a lateral and yaw error of its traversal: the ground
    1.8 m below the sensor, and per column an obstacle (a wall, a car) 6-60 m away; returns
    beyond 80 m are dropped. 5 x 3 frames of 64 x 1100 rays give about 1 M points.
    """
    rng = np.random.default_rng(seed)
    elev = np.deg2rad(np.linspace(-25.0, 15.0, beams))
    azim = np.linspace(-np.pi, np.pi, columns, endpoint=False)
    clouds = []
    for _ in range(traversals):
        lateral, yaw = rng.normal(0.0, 1.5), rng.normal(0.0, 0.02)
        for off in offsets:
            az, el = np.meshgrid(azim, elev, indexing='ij')            # (columns, beams)
            ground = np.where(el < -0.01, 1.8 / np.tan(-np.minimum(el, -0.01)), np.inf)
            obstacle = rng.uniform(6.0, 60.0, (columns, 1)) / np.cos(el)
            rng_m = np.minimum(ground, obstacle) * rng.uniform(0.99, 1.01, el.shape)
            keep = rng_m < 80.0
            r, a, e = rng_m[keep], az[keep] + yaw, el[keep]
            clouds.append(np.stack([r * np.cos(e) * np.cos(a) + off,
                                    r * np.cos(e) * np.sin(a) + lateral,
                                    r * np.sin(e)], 1))
    return np.concatenate(clouds).astype(np.float32)


def numpy_zbuffer(points, lidar2img, hw, min_depth=1e-5):
    """The reference: per camera project, mask, ``np.maximum.at`` into a -1 buffer."""
    h, w = hw
    out = np.full((len(lidar2img), h * w), -1.0, dtype=np.float32)
    homo = np.concatenate([points[:, :3], np.ones((len(points), 1), np.float32)], 1)
    for c, m in enumerate(lidar2img):
        q = homo @ m.T
        z = q[:, 2]
        front = z > min_depth
        q, z = q[front], z[front]
        u = np.floor(q[:, 0] / z)
        v = np.floor(q[:, 1] / z)
        ok = (u >= 0) & (u < w) & (v >= 0) & (v < h)
        np.maximum.at(out[c], (v[ok] * w + u[ok]).astype(np.int64), z[ok])
    return out.reshape(len(lidar2img), h, w)


def _best_of(fn, repeats):
    best = np.inf
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def bench_render(repeats=5, threads=1, hw=(384, 800), **sample_kw):
    """Time both renderers on one thread, in scan order and shuffled; a dict of figures."""
    torch.set_num_threads(threads)
    l2i = ring_cameras(hw)
    scan = lyft_sized_sample(**sample_kw)
    shuffled = scan[np.random.default_rng(1).permutation(len(scan))]
    out = dict(points=len(scan), cameras=len(l2i), hw=hw, threads=threads)
    for order, pts in (('scan', scan), ('shuffled', shuffled)):
        t_ref, ref = _best_of(lambda: numpy_zbuffer(pts, l2i, hw), repeats)
        tp, tl = torch.from_numpy(pts), torch.from_numpy(l2i)
        t_ours, ours = _best_of(lambda: render_depth(tp, tl, hw), repeats)
        ours = ours.numpy()
        out[order] = dict(numpy_ms=1e3 * t_ref, render_depth_ms=1e3 * t_ours,
                          speedup=t_ref / t_ours, filled_pixels=int((ref > 0).sum()),
                          identical=bool(np.array_equal(ours, ref)))
    return out


def bench_render_chunks(chunk_sizes=(16, 32, 64), repeats=5, threads=1, hw=(384, 800),
                        **sample_kw):
    """``render_depth`` on the scan-ordered sample per culling chunk size: time, and how
    many cameras each point is projected for (chunk size 1: single points, the least any
    chunking can reach up to the test's margin)."""
    from asyncdepth_plugin.ops.render_depth import _visible_chunks
    torch.set_num_threads(threads)
    tl = torch.from_numpy(ring_cameras(hw))
    tp = torch.from_numpy(lyft_sized_sample(**sample_kw))

    def cameras_per_point(size):
        n = tp.shape[0] // size
        vis = _visible_chunks(tp[:n * size].view(n, size, 3), tl[:, :3], hw, 1e-5)
        return float(vis.sum()) * size / (n * size)

    rows = [dict(chunk_size=1, ms=None, cameras_per_point=cameras_per_point(1))]
    for size in chunk_sizes:
        t, _ = _best_of(lambda: render_depth(tp, tl, hw, chunk_size=size), repeats)
        rows.append(dict(chunk_size=size, ms=1e3 * t, cameras_per_point=cameras_per_point(size)))
    return rows


def bench_featurizer(config, img_hw=(96, 128), num_traversals=5, repeats=5, threads=1,
                     featurizer=None):
    """Forward latency and peak memory of an FCOS3D + AsyncDepth config with and without
    its depth branch, same input.

    The variant without the branch is the same detector as ``FCOSMono3D`` with the head's
    in_channels restored to the image neck's. Each variant runs in a fresh process (so
    that peak memory is its own): it builds the model, times one eval-mode forward
    (features + head, no box decoding or NMS) of one image of ``img_hw`` with
    ``num_traversals`` depth maps, best of ``repeats`` after a warm-up, and reads the
    process's peak resident memory. ``featurizer`` picks a depth branch of the config's
    ``depth_featurizers`` (the shorthand ``depth_featurizer_type``; default the config's).

    Returns:
        dict: ``with`` / ``without`` (``ms``, ``model_mb`` resident after building,
        ``peak_mb`` the process's peak), ``overhead_ms``, ``overhead_pct`` and the sizes.
    """
    ctx = multiprocessing.get_context('spawn')
    out = dict(img_hw=tuple(img_hw), num_traversals=num_traversals, threads=threads,
               featurizer=featurizer)
    for variant in ('without', 'with'):
        with ctx.Pool(1) as pool:
            out[variant] = pool.apply(_featurizer_variant, (config, variant, tuple(img_hw),
                                                             num_traversals, repeats, threads,
                                                             featurizer))
    out['overhead_ms'] = out['with']['ms'] - out['without']['ms']
    out['overhead_pct'] = 100 * (out['with']['ms'] / out['without']['ms'] - 1)
    return out


def _resident_mb():
    with open('/proc/self/statm') as f:
        return int(f.read().split()[1]) * resource.getpagesize() / 2**20


def _child_model_cfg(config, threads, featurizer=None):
    """In a benchmark's child process: register the plugin, set the threads, and return
    the model config of ``config`` (``featurizer``: the shorthand
    ``depth_featurizer_type``)."""
    import warnings
    warnings.filterwarnings('ignore', message='pkg_resources is deprecated')
    from mmdet3d.utils import register_all_modules
    from mmengine.config import Config

    import asyncdepth_plugin  # noqa: F401  (registers the plugin in the child)
    from asyncdepth_plugin.engine import apply_shorthands

    register_all_modules(init_default_scope=True)
    torch.set_num_threads(threads)
    cfg = Config.fromfile(config)
    short = {} if featurizer is None else dict(depth_featurizer_type=featurizer)
    return copy.deepcopy(apply_shorthands(cfg, short).model)


def _featurizer_variant(config, variant, img_hw, num_traversals, repeats, threads,
                        featurizer=None):
    """One variant of :func:`bench_featurizer`, in its own process."""
    from mmdet3d.registry import MODELS
    mcfg = _child_model_cfg(config, threads, featurizer)
    if variant == 'without':
        mcfg.type = 'FCOSMono3D'
        mcfg.pop('depth_featurizer')
        mcfg.pop('fusion')
        mcfg.bbox_head.in_channels = mcfg.neck.out_channels
    model = MODELS.build(mcfg).eval()
    model_mb = _resident_mb()
    h, w = img_hw
    gen = torch.Generator().manual_seed(0)
    inputs = dict(imgs=torch.rand(1, 3, h, w, generator=gen) * 255)
    if variant == 'with':
        inputs.update(past_depth=torch.rand(1, num_traversals, h, w, generator=gen) * 40,
                      past_mask=torch.ones(1, num_traversals, dtype=torch.bool))
    with torch.no_grad():
        model.bbox_head(model.extract_feat(inputs))  # warm-up
        t, _ = _best_of(lambda: model.bbox_head(model.extract_feat(inputs)), repeats)
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return dict(ms=1e3 * t, model_mb=model_mb, peak_mb=peak_mb)


def bench_pipeline(config, data_root, num_samples=120, batch_size=4, threads=2, seed=0,
                   featurizer=None):
    """Data loading against the training step, on a prepared SynthTown world.

    Times the training pipeline of ``config`` (AsyncDepth: images, past traversals,
    rendering) per sample over ``num_samples`` shuffled camera samples (the same order
    for every variant), in this process: the baseline's pipeline (images only), the
    AsyncDepth pipeline without the decoded-frame cache (``cache_mb=0``), and with it,
    cold (first pass) and warm (the same samples again: a later epoch). Then one
    training step of the AsyncDepth model (depth branch ``featurizer``, a key of the
    config's ``depth_featurizers``; default the config's) on a batch of ``batch_size``
    samples with ``threads`` threads, the reference the loading must keep up with.

    Returns:
        dict: per variant ``ms`` per sample; ``step_ms``; ``cache_hit_rate`` (warm pass).
    """
    import warnings
    warnings.filterwarnings('ignore', message='pkg_resources is deprecated')
    from mmdet3d.registry import DATASETS, MODELS
    from mmdet3d.utils import register_all_modules
    from mmengine.config import Config
    from mmengine.dataset import pseudo_collate

    from asyncdepth_plugin.engine import apply_shorthands
    register_all_modules(init_default_scope=True)
    short = dict(data_root=data_root.rstrip('/') + '/')
    if featurizer is not None:
        short['depth_featurizer_type'] = featurizer
    cfg = apply_shorthands(Config.fromfile(config), short)
    order = np.random.default_rng(seed)

    def build(pipeline, cache_mb=None):
        ds_cfg = copy.deepcopy(cfg.train_dataloader.dataset)
        ds_cfg.pipeline = copy.deepcopy(pipeline)
        for t in ds_cfg.pipeline:
            if t['type'] == 'LoadPastTraversals' and cache_mb is not None:
                t['cache_mb'] = cache_mb
        return DATASETS.build(ds_cfg)

    def timed(ds, idx):
        np.random.seed(seed)                   # the same random draws for every variant
        start = time.perf_counter()
        for i in idx:
            ds[int(i)]
        return 1000 * (time.perf_counter() - start) / len(idx)

    torch.set_num_threads(1)
    base = build(cfg.train_pipeline)
    idx = order.permutation(len(base))[:num_samples]
    out = dict(samples=len(idx), dataset_samples=len(base))
    out['baseline_ms'] = timed(base, idx)
    out['uncached_ms'] = timed(build(cfg.train_dataloader.dataset.pipeline, 0), idx)
    cached = build(cfg.train_dataloader.dataset.pipeline)
    out['cold_ms'] = timed(cached, idx)
    load = next(t for t in cached.pipeline.transforms if type(t).__name__ ==
                'LoadPastTraversals')
    hits, misses = load.cache.hits, load.cache.misses
    out['warm_ms'] = timed(cached, idx)
    out['cache_hit_rate'] = (load.cache.hits - hits) / max(
        1, load.cache.hits - hits + load.cache.misses - misses)
    out['cache_mb'] = load.cache.nbytes / 2**20
    # the reference: one training step (forward, backward, AdamW) on one batch
    torch.set_num_threads(threads)
    model = MODELS.build(cfg.model).train()
    opt = torch.optim.AdamW(model.parameters(), 1e-4)
    batch = pseudo_collate([cached[int(i)] for i in idx[:batch_size]])

    def step():
        data = model.data_preprocessor(batch, True)
        losses = model(**data, mode='loss')
        loss = sum(v for k, v in losses.items() if k.startswith('loss'))
        opt.zero_grad()
        loss.backward()
        opt.step()
    step()                                     # warm-up
    out['step_ms'] = 1000 * _best_of(step, 3)[0]
    out.update(batch_size=batch_size, threads=threads)
    return out


def sort_cumsum_pool(feats: torch.Tensor, batch_idx: torch.Tensor, ix: torch.Tensor,
                     iy: torch.Tensor, batch_size: int,
                     grid_yx: Tuple[int, int]) -> torch.Tensor:
    """BEV pooling by sorting the points by cell and differencing a cumulative sum at the
    cell boundaries (the algorithm of BEVFusion's ``bev_pool`` and of Lift-Splat's
    QuickCumsum), in torch, for comparison with ``ops.bev_pool``. Same arguments and
    output, (B, C, Y, X); the cumulative sum runs in the features' dtype."""
    ny, nx = int(grid_yx[0]), int(grid_yx[1])
    cell = (batch_idx * ny + iy) * nx + ix
    cell, order = torch.sort(cell)
    csum = feats[order].cumsum(0)
    ends = torch.ones_like(cell, dtype=torch.bool)
    ends[:-1] = cell[1:] != cell[:-1]                 # the last point of each cell's run
    csum, cell = csum[ends], cell[ends]
    sums = torch.cat([csum[:1], csum[1:] - csum[:-1]])
    out = feats.new_zeros(batch_size * ny * nx, feats.shape[1])
    out[cell] = sums
    return out.view(batch_size, ny, nx, -1).permute(0, 3, 1, 2).contiguous()


def bench_bev_pool(num_cams=6, num_bins=118, feat_hw=(48, 100), channels=80,
                   grid_yx=(256, 256), repeats=3, threads=1, loop_points=20000, seed=0):
    """Frustum points per second of ``ops.bev_pool``, of the sort + cumulative-sum
    algorithm (:func:`sort_cumsum_pool`) and of the per-point loop reference.

    Random features and cells for ``num_cams x num_bins x h x w`` points (one sample);
    ``bev_pool`` and the sort + cumsum pool them all, the loop a random subset of
    ``loop_points`` (it is linear in the points), and the outputs are compared.

    Returns:
        dict: ``points``, ``bev_pool_ms``, ``bev_pool_mpts_s``, ``cumsum_ms``,
        ``cumsum_mpts_s``, ``cumsum_max_diff`` (max abs difference to ``bev_pool``; the
        cumulative sum loses precision over millions of points), ``loop_points``,
        ``loop_ms``, ``loop_mpts_s``, ``speedup`` (over the loop), ``identical`` (max abs
        difference to the loop on the subset below 1e-4), ``threads`` and the sizes.
    """
    from asyncdepth_plugin.ops import bev_pool, bev_pool_reference
    torch.set_num_threads(threads)
    g = torch.Generator().manual_seed(seed)
    m = num_cams * num_bins * feat_hw[0] * feat_hw[1]
    feats = torch.randn(m, channels, generator=g)
    iy = torch.randint(0, grid_yx[0], (m,), generator=g)
    ix = torch.randint(0, grid_yx[1], (m,), generator=g)
    b = torch.zeros(m, dtype=torch.long)
    t, pooled = _best_of(lambda: bev_pool(feats, b, ix, iy, 1, grid_yx), repeats)
    t_cs, cs = _best_of(lambda: sort_cumsum_pool(feats, b, ix, iy, 1, grid_yx), repeats)
    sub = torch.randperm(m, generator=g)[:loop_points]
    args = (feats[sub], b[sub], ix[sub], iy[sub], 1, grid_yx)
    t_loop, ref = _best_of(lambda: bev_pool_reference(*args), 1)
    fast = bev_pool(*args)
    return dict(points=m, bev_pool_ms=1e3 * t, bev_pool_mpts_s=m / t / 1e6,
                cumsum_ms=1e3 * t_cs, cumsum_mpts_s=m / t_cs / 1e6,
                cumsum_max_diff=float((cs - pooled).abs().max()),
                loop_points=len(sub), loop_ms=1e3 * t_loop,
                loop_mpts_s=len(sub) / t_loop / 1e6,
                speedup=(m / t) / (len(sub) / t_loop),
                identical=bool((fast - ref).abs().max() < 1e-4), threads=threads,
                num_cams=num_cams, num_bins=num_bins, feat_hw=tuple(feat_hw),
                channels=channels, grid_yx=tuple(grid_yx))


def bench_lss(config, img_hw=(96, 128), num_traversals=5, repeats=3, threads=1):
    """Lift-Splat forward latency and peak memory with and without its AsyncDepth branch.

    As :func:`bench_featurizer`: each variant in a fresh process, one eval-mode forward
    (image features, view transform, BEV encoder, head; no box decoding) of one sample of
    six ring cameras at ``img_hw``, best of ``repeats`` after a warm-up. The variant
    without the branch is ``LSSDetector`` with the view transform's in_channels restored.

    Returns:
        dict: ``with`` / ``without`` (``ms``, ``model_mb``, ``peak_mb``), ``overhead_ms``,
        ``overhead_pct`` and the sizes.
    """
    ctx = multiprocessing.get_context('spawn')
    out = dict(img_hw=tuple(img_hw), num_traversals=num_traversals, threads=threads)
    for variant in ('without', 'with'):
        with ctx.Pool(1) as pool:
            out[variant] = pool.apply(_lss_variant, (config, variant, tuple(img_hw),
                                                     num_traversals, repeats, threads))
    out['overhead_ms'] = out['with']['ms'] - out['without']['ms']
    out['overhead_pct'] = 100 * (out['with']['ms'] / out['without']['ms'] - 1)
    return out


def _lss_variant(config, variant, img_hw, num_traversals, repeats, threads):
    """One variant of :func:`bench_lss`, in its own process."""
    from mmdet3d.registry import MODELS
    from mmdet3d.structures import Det3DDataSample
    mcfg = _child_model_cfg(config, threads)
    if variant == 'without':
        mcfg.type = 'LSSDetector'
        mcfg.pop('depth_featurizer')
        mcfg.pop('fusion')
    model = MODELS.build(mcfg).eval()
    model_mb = _resident_mb()
    h, w = img_hw
    k, l2c = ring_camera_calibration(img_hw)
    sample = Det3DDataSample(metainfo=dict(cam2img=list(k), lidar2cam=list(l2c)))
    gen = torch.Generator().manual_seed(0)
    inputs = dict(imgs=torch.rand(1, 6, 3, h, w, generator=gen) * 255)
    if variant == 'with':
        inputs.update(past_depth=torch.rand(1, 6, num_traversals, h, w, generator=gen) * 40,
                      past_mask=torch.ones(1, num_traversals, dtype=torch.bool))
    with torch.no_grad():
        model._forward(inputs, [sample])                       # warm-up
        t, _ = _best_of(lambda: model._forward(inputs, [sample]), repeats)
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return dict(ms=1e3 * t, model_mb=model_mb, peak_mb=peak_mb)


def synthetic_drives(num_drives=60, frames=200, roads=6, spacing=2.0, points=4000, seed=0):
    """MapDrive list: ``num_drives`` drives spread over ``roads`` parallel roads 40 m apart,
    one keyframe every ``spacing`` m (with lateral jitter), each drive on its own day; a
    frame's cloud is ``points`` points of a ground ring and walls (scan order)."""
    from asyncdepth_plugin.datasets.traversals import MapDrive
    rng = np.random.default_rng(seed)
    az = np.linspace(-np.pi, np.pi, points, endpoint=False)
    out = []
    for k in range(num_drives):
        road = k % roads
        e2g = np.tile(np.eye(4), (frames, 1, 1))
        e2g[:, 0, 3] = np.arange(frames) * spacing + rng.uniform(-0.5, 0.5, frames)
        e2g[:, 1, 3] = 40.0 * road + rng.uniform(-1.0, 1.0, frames)
        l2g = e2g.copy()
        l2g[:, 2, 3] += 1.8
        r = 8 + 30 * rng.random(points)

        def cloud(i, r=r):
            ring = r * (1 + 0.01 * np.sin(i + az))
            return np.stack([ring * np.cos(az), ring * np.sin(az),
                             -1.8 + 0.3 * np.cos(3 * az)], 1).astype(np.float32)
        out.append(MapDrive(name=f'road{road}-drive{k:03d}',
                            tokens=[f'{k:03d}-{i:04d}' for i in range(frames)],
                            timestamps=86400.0 * k + np.arange(frames, dtype=float),
                            ego2global=e2g, lidar2global=l2g, points=cloud))
    return out


def _percentiles(ms):
    return dict(p50_ms=float(np.percentile(ms, 50)), p95_ms=float(np.percentile(ms, 95)),
                max_ms=float(np.max(ms)))


def bench_map(work_dir, num_drives=60, frames=200, queries=2000, n=5, points=4000,
              data_root=None, seed=0):
    """Figures of the traversal map (see the module docstring); ``work_dir`` must be new."""
    import os.path as osp

    from asyncdepth_plugin.datasets.traversals import TraversalMap
    from asyncdepth_plugin.datasets.traversals.store import store_size
    drives = synthetic_drives(num_drives + 1, frames, points=points, seed=seed)
    tmap = TraversalMap.create(osp.join(work_dir, 'synthetic'))
    start = time.perf_counter()
    for d in drives[:-1]:
        tmap.append_drive(d)
    build_s = time.perf_counter() - start
    start = time.perf_counter()
    appended = tmap.append_drive(drives[-1])
    append_s = time.perf_counter() - start
    start = time.perf_counter()
    reader = TraversalMap(tmap.map_dir).preload()
    open_s = time.perf_counter() - start
    rng = np.random.default_rng(seed + 1)
    span = frames * 2.0
    poses = np.tile(np.eye(4), (queries, 1, 1))
    poses[:, 0, 3] = rng.uniform(25, span - 25, queries)
    poses[:, 1, 3] = 40.0 * rng.integers(0, 6, queries) + rng.uniform(-1, 1, queries)
    times = 86400.0 * rng.uniform(1, num_drives + 1, queries)
    found, select_ms, full_ms = [], [], []
    for p, t in zip(poses, times):
        a = time.perf_counter()
        ans = reader.query(p, t, n, points=False)
        select_ms.append(1e3 * (time.perf_counter() - a))
        found.append(len(ans.traversals))
    for p, t in zip(poses[:200], times[:200]):
        a = time.perf_counter()
        reader.query(p, t, n, points=True)
        full_ms.append(1e3 * (time.perf_counter() - a))
    total = tmap.num_frames
    km = sum(d['km'] for d in tmap.manifest['drives'].values())
    nbytes = sum(d['bytes'] for d in tmap.manifest['drives'].values())
    out = dict(keyframes=total, drives=len(drives), tiles=len(tmap.manifest['tiles']),
               points_per_frame=points, build_s=build_s,
               build_frames_s=(total - appended['frames']) / build_s,
               append_frames=appended['frames'], append_s=append_s,
               append_frames_s=appended['frames'] / append_s, open_s=open_s,
               select=_percentiles(select_ms), with_points=_percentiles(full_ms),
               mean_traversals=float(np.mean(found)), queries=queries,
               synthetic_bytes_per_km_per_traversal=nbytes / km,
               threads=torch.get_num_threads())
    if data_root is not None:
        import mmengine

        from asyncdepth_plugin.datasets.traversals import build_lyft_map
        prepared = osp.join(data_root, 'lyft-resplit')
        meta = mmengine.load(osp.join(prepared, 'lyft_infos_test.pkl'))['metainfo']
        real = osp.join(work_dir, 'synthtown')
        stats = build_lyft_map(osp.join(data_root, 'synthtown-lyft'), real,
                               scenes=meta['scenes'], progress=False)
        summary = mmengine.load(osp.join(prepared, 'summary.json'))
        out['synthtown'] = dict(
            drives=stats['appended'], frames=stats['frames'], km=stats['km'],
            map_bytes_per_km_per_traversal=stats['bytes'] / stats['km'],
            store_bytes_per_km_per_traversal=summary['storage'].get(
                'bytes_per_km_per_traversal'),
            store_total_bytes=store_size(osp.join(prepared, 'traversal_store')),
            map_total_bytes=stats['bytes'])
    return out
