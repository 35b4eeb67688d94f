"""Benchmarks printed by tools/benchmark.py: ratios against references run in the same process.

- ``featurizer``: forward latency with and without the AsyncDepth branch, same input.
- ``render``: ``ops.render_depth`` on a Lyft-sized sample (6 cameras at 384 x 800, 5
  traversals x 3 frames, about 1 M points) on one CPU thread, against a straightforward
  numpy z-buffer (``np.maximum.at``) with the same rule; outputs must be identical.
"""
import time

import numpy as np
import torch

from .ops import render_depth

__all__ = ['lyft_sized_sample', 'numpy_zbuffer', 'bench_render', 'bench_featurizer']


def lyft_sized_sample(num_points=1_000_000, hw=(384, 800), seed=0):
    """Points around the ego (P, 3) and 6 ring cameras' lidar2img (6, 4, 4), float32."""
    rng = np.random.default_rng(seed)
    r = 60.0 * np.sqrt(rng.random(num_points))
    a = rng.uniform(-np.pi, np.pi, num_points)
    pts = np.stack([r * np.cos(a), r * np.sin(a), rng.uniform(-2.0, 5.0, num_points)], 1)
    h, w = hw
    k = np.array([[0.72 * w, 0, w / 2, 0], [0, 0.72 * w, 0.55 * h, 0], [0, 0, 1, 0],
                  [0, 0, 0, 1.0]])
    axes = np.array([[0, -1, 0, 0], [0, 0, -1, 0], [1, 0, 0, 0], [0, 0, 0, 1.0]])
    mats = []
    for yaw in np.deg2rad([0, -55, -110, 180, 110, 55]):
        c, s = np.cos(-yaw), np.sin(-yaw)
        rz = np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
        mats.append(k @ axes @ rz)
    return pts.astype(np.float32), np.stack(mats).astype(np.float32)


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


def bench_render(num_points=1_000_000, hw=(384, 800), repeats=5, threads=1):
    """Time both renderers on one thread; returns a dict of figures."""
    torch.set_num_threads(threads)
    pts, l2i = lyft_sized_sample(num_points, hw)
    t_ref, ref = _best_of(lambda: numpy_zbuffer(pts, l2i, hw), repeats)
    tp, tl = torch.from_numpy(pts), torch.from_numpy(l2i)
    t_ours, ours = _best_of(lambda: render_depth(tp, tl, hw), repeats)
    ours = ours.numpy()
    same_pixels = bool(np.array_equal(ours > 0, ref > 0))
    max_diff = float(np.abs(ours - ref).max())
    return dict(points=num_points, cameras=len(l2i), hw=hw, threads=threads,
                numpy_ms=1e3 * t_ref, render_depth_ms=1e3 * t_ours, speedup=t_ref / t_ours,
                filled_pixels=int((ref > 0).sum()), same_pixels=same_pixels,
                max_abs_diff=max_diff)


def bench_featurizer(config, img_hw=(96, 128), num_traversals=5, repeats=5, threads=1):
    """Forward latency of a detector with and without its AsyncDepth branch, same input.

    Builds ``config``'s model (AsyncDepth) and the same detector with the depth branch
    removed (its head's in_channels restored to the image channels); times one eval-mode
    forward (features + head, without box decoding and NMS) of one image of ``img_hw``
    with ``num_traversals`` depth maps.

    Returns:
        dict: ``with_ms``, ``without_ms``, ``overhead_ms``, ``overhead_pct`` and the sizes.
    """
    import copy

    from mmdet3d.registry import MODELS
    from mmengine.config import Config

    torch.set_num_threads(threads)
    cfg = Config.fromfile(config)
    with_cfg = copy.deepcopy(cfg.model)
    without_cfg = copy.deepcopy(cfg.model)
    without_cfg.type = 'FCOSMono3D'
    without_cfg.pop('depth_featurizer')
    without_cfg.pop('fusion')
    without_cfg.bbox_head.in_channels = without_cfg.neck.out_channels
    h, w = img_hw
    img = torch.rand(1, 3, h, w) * 255
    depth = torch.rand(1, num_traversals, h, w) * 40
    mask = torch.ones(1, num_traversals, dtype=torch.bool)
    out = {}
    for name, mcfg in (('with', with_cfg), ('without', without_cfg)):
        model = MODELS.build(mcfg).eval()
        inputs = dict(imgs=img) if name == 'without' else dict(imgs=img, past_depth=depth,
                                                               past_mask=mask)
        with torch.no_grad():
            model.extract_feat(inputs)  # warm-up
            t, _ = _best_of(lambda: model.bbox_head(model.extract_feat(inputs)), repeats)
        out[f'{name}_ms'] = 1e3 * t
    out.update(img_hw=img_hw, num_traversals=num_traversals, threads=threads,
               overhead_ms=out['with_ms'] - out['without_ms'],
               overhead_pct=100 * (out['with_ms'] / out['without_ms'] - 1))
    return out
