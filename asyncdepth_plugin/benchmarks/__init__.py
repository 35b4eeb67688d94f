"""Benchmarks printed by ``tools/benchmark.py``: ratios against references run in the same
process. Not imported by ``import asyncdepth_plugin``.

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
  cumulative-sum algorithm of BEVFusion's ``bev_pool`` (``ops.sort_cumsum_pool``) and a
  per-point Python loop (``ops.bev_pool_reference``, timed on a subset), in frustum
  points per second, at the SynthTown and the paper sizes; the outputs are compared.
- ``lss``: Lift-Splat forward latency and peak memory with and without the AsyncDepth
  branch (six ring cameras), each variant in a fresh process.
- ``paper_pipeline``: time and memory per sample of the paper configs' complete training
  pipelines (Lift-Splat and FCOS3D, Lyft-sized synthetic sample) per data-loader worker,
  and the workers per GPU that the training step implies.
- ``map``: the traversal map (``datasets/traversals/map.py``) on synthesised drives
  (parallel roads, drives on different days, a spinning-LiDAR-like cloud per keyframe):
  build and append throughput, query latency p50 / p95 (frame selection alone, and with
  the points decoded), and bytes per km per traversal; with a prepared SynthTown world,
  the same bytes figure for its test drives against its traversal store.
"""
from .map import bench_map
from .models import bench_featurizer, bench_lss
from .ops import bench_bev_pool, bench_render, bench_render_chunks
from .paper_pipeline import bench_paper_pipeline, paper_pipeline_report
from .pipeline import bench_pipeline
from .samples import lyft_sized_sample, ring_camera_calibration, ring_cameras, synthetic_drives

__all__ = ['bench_render', 'bench_render_chunks', 'bench_bev_pool', 'bench_featurizer',
           'bench_lss', 'bench_pipeline', 'bench_paper_pipeline', 'paper_pipeline_report',
           'bench_map', 'lyft_sized_sample', 'ring_cameras',
           'ring_camera_calibration', 'synthetic_drives']
