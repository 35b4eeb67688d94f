"""Print the project's benchmarks (ratios against references measured in the same run).

    python tools/benchmark.py [--repeats 5]
        [--only render|featurizer|pipeline|paper_pipeline|bev_pool|lss|map]
        [--paper-hw 384 800] [--paper-repeats 2] [--data-root DATA]
        [--paper-samples 10] [--step-ms MS [MS ...]]

Figures are for one CPU thread; docs/benchmarks.md records a run. The pipeline benchmark
needs a prepared SynthTown world (``--data-root``: the folder holding synthtown-lyft/
and synthtown-lyft-resplit/, e.g. work_dirs/demo/data after ``make demo``).
"""
import argparse
import os.path as osp
import warnings

warnings.filterwarnings('ignore', message='pkg_resources is deprecated')

from asyncdepth_plugin.benchmarks import (  # noqa: E402
    bench_bev_pool,
    bench_featurizer,
    bench_lss,
    bench_map,
    bench_paper_pipeline,
    bench_pipeline,
    bench_render,
    bench_render_chunks,
    paper_pipeline_report,
)

CONFIGS = osp.join(osp.dirname(osp.abspath(__file__)), '..', 'configs', 'asyncdepth')
SYNTHTOWN = osp.join(CONFIGS,
                     'fcos3d-asyncdepth_r18-scratch_fpn_head-gn_1xb4-3000it_synthtown-lyft-mono3d.py')
PAPER = osp.join(CONFIGS,
                 'fcos3d-asyncdepth_r101-caffe-dcn_fpn_head-gn_4xb4-20e_lyft-resplit-mono3d.py')
LSS_SYNTHTOWN = osp.join(CONFIGS, 'lss-asyncdepth_r18-scratch_resnet-bev_centerhead_1xb2-3000it_'
                         'synthtown-lyft.py')
LSS_PAPER = osp.join(CONFIGS, 'lss-asyncdepth_swin-t_resnet-bev_centerhead_4xb2-20e_'
                         'lyft-resplit.py')


def print_bev_pool(repeats):
    sizes = (('SynthTown CPU config (6 cameras, 59 bins, 12 x 16 features, 32 channels, '
              '128 x 128 BEV)', dict(num_bins=59, feat_hw=(12, 16), channels=32,
                                     grid_yx=(128, 128))),
             ('paper size (6 cameras, 118 bins, 48 x 100 features, 80 channels, 256 x 256 '
              'BEV)', dict()))
    for name, kw in sizes:
        r = bench_bev_pool(repeats=repeats, **kw)
        print(f"bev_pool, {name}: {r['points'] / 1e6:.2f} M frustum points, "
              f"{r['threads']} thread")
        print(f"  ops.bev_pool (index_add_) {r['bev_pool_ms']:8.1f} ms = "
              f"{r['bev_pool_mpts_s']:7.2f} M points/s; sort + cumsum {r['cumsum_ms']:8.1f} "
              f"ms = {r['cumsum_mpts_s']:7.2f} M points/s (max difference "
              f"{r['cumsum_max_diff']:.1e}); index_add_ "
              f"{r['cumsum_ms'] / r['bev_pool_ms']:.1f}x faster")
        print(f"  loop reference on "
              f"{r['loop_points']} points {r['loop_ms']:8.1f} ms = {r['loop_mpts_s']:.4f} M "
              f"points/s; {r['speedup']:.0f}x; same sums: {r['identical']}")


def print_map(data_root, drives, frames):
    import tempfile
    with tempfile.TemporaryDirectory() as work:
        r = bench_map(work, num_drives=drives, frames=frames, data_root=data_root)
    print(f"traversal map: {r['keyframes']} keyframes in {r['drives']} synthesised drives, "
          f"{r['tiles']} tiles of 50 m, {r['points_per_frame']} points per frame, "
          f"{r['threads']} torch threads (the map itself is numpy)")
    print(f"  build: {r['build_s']:.1f} s = {r['build_frames_s']:.0f} keyframes/s; append "
          f"one drive ({r['append_frames']} keyframes) to it: {r['append_s'] * 1e3:.0f} ms = "
          f"{r['append_frames_s']:.0f} keyframes/s; open and preload (every tile and drive "
          f"table, checksums): {r['open_s'] * 1e3:.0f} ms")
    for key, name in (('select', 'frame selection'), ('with_points', 'with the points')):
        q = r[key]
        print(f"  query ({name}, N = 5): p50 {q['p50_ms']:.2f} ms, p95 {q['p95_ms']:.2f} ms, "
              f"max {q['max_ms']:.2f} ms")
    print(f"  {r['mean_traversals']:.1f} traversals per query on average "
          f"({r['queries']} queries at random poses and times); synthetic clouds: "
          f"{r['synthetic_bytes_per_km_per_traversal'] / 1e6:.2f} MB per km per traversal")
    if 'synthtown' in r:
        s = r['synthtown']
        print(f"  SynthTown test drives ({s['drives']}, {s['frames']} keyframes, "
              f"{s['km']:.2f} km): map {s['map_bytes_per_km_per_traversal'] / 1e6:.2f} MB per "
              f"km per traversal (every keyframe), traversal store "
              f"{(s['store_bytes_per_km_per_traversal'] or 0) / 1e6:.2f} MB (the frames the "
              f"index references)")


def print_lss(name, config, hw, repeats):
    f = bench_lss(config, img_hw=hw, repeats=repeats)
    print(f"Lift-Splat forward, {name}, six cameras {hw[0]}x{hw[1]}, "
          f"{f['num_traversals']} traversals, {f['threads']} thread, best of {repeats}, each "
          f"variant in its own process:")
    for v in ('without', 'with'):
        print(f"  {v + ' AsyncDepth:':20s} {f[v]['ms']:9.1f} ms; resident after build "
              f"{f[v]['model_mb']:7.0f} MB, peak {f[v]['peak_mb']:7.0f} MB")
    print(f"  overhead {f['overhead_ms']:.1f} ms ({f['overhead_pct']:+.0f} %); peak memory "
          f"{f['with']['peak_mb'] - f['without']['peak_mb']:+.0f} MB")


def print_render(repeats):
    r = bench_render(repeats=repeats)
    print(f"render_depth: a Lyft-sized sample, {r['points']} points (5 traversals x 3 "
          f"frames), {r['cameras']} cameras at {r['hw'][0]}x{r['hw'][1]}, "
          f"{r['threads']} thread, best of {repeats}")
    for order in ('scan', 'shuffled'):
        o = r[order]
        print(f"  {order + ' order:':16s} numpy z-buffer {o['numpy_ms']:7.1f} ms, "
              f"ops.render_depth {o['render_depth_ms']:7.1f} ms, speed-up "
              f"{o['speedup']:.2f}x, identical output: {o['identical']} "
              f"({o['filled_pixels']} filled pixels)")
    print(f'render_depth by culling chunk size, scan order, best of {repeats}:')
    for row in bench_render_chunks(repeats=repeats):
        ms = 'not timed' if row['ms'] is None else f"{row['ms']:7.1f} ms"
        print(f"  chunk {row['chunk_size']:3d}: {ms}, each point projected for "
              f"{row['cameras_per_point']:.2f} of 6 cameras")


def print_featurizer(name, config, hw, repeats, featurizer=None):
    f = bench_featurizer(config, img_hw=hw, repeats=repeats, featurizer=featurizer)
    print(f"featurizer overhead, {name}, one image {hw[0]}x{hw[1]}, {f['num_traversals']} "
          f"traversals, {f['threads']} thread, best of {repeats}, each variant in its own "
          f"process:")
    for v in ('without', 'with'):
        print(f"  {v + ' AsyncDepth:':20s} {f[v]['ms']:9.1f} ms; resident after build "
              f"{f[v]['model_mb']:7.0f} MB, peak {f[v]['peak_mb']:7.0f} MB")
    print(f"  overhead {f['overhead_ms']:.1f} ms ({f['overhead_pct']:+.0f} %); peak memory "
          f"{f['with']['peak_mb'] - f['without']['peak_mb']:+.0f} MB")


def print_pipeline(data_root, num_samples):
    p = bench_pipeline(SYNTHTOWN, data_root, num_samples=num_samples, featurizer='compact')
    print(f"training pipeline, SynthTown AsyncDepth config (step: the compact depth branch), "
          f"{p['samples']} shuffled camera "
          f"samples of {p['dataset_samples']}, 1 thread, per sample:")
    for key, name in (('baseline_ms', 'baseline (images only)'),
                      ('uncached_ms', 'AsyncDepth, cache off'),
                      ('cold_ms', 'AsyncDepth, cache, 1st pass'),
                      ('warm_ms', 'AsyncDepth, cache, 2nd pass')):
        print(f"  {name + ':':30s} {p[key]:6.1f} ms ({1000 / p[key]:6.1f} samples/s)")
    batch = p['batch_size'] * p['warm_ms']
    print(f"  cache: {p['cache_hit_rate']:.0%} hits on the 2nd pass, {p['cache_mb']:.0f} MB; "
          f"2nd pass {p['uncached_ms'] / p['warm_ms']:.2f}x faster than cache off")
    print(f"  one training step (batch {p['batch_size']}, {p['threads']} threads): "
          f"{p['step_ms']:.0f} ms; loading its batch (cache warm, one worker) "
          f"{batch:.0f} ms = {100 * batch / p['step_ms']:.0f} % of it "
          f"(cache off: {100 * p['batch_size'] * p['uncached_ms'] / p['step_ms']:.0f} %)")


def print_paper_pipeline(samples, step_ms):
    results = bench_paper_pipeline({'lss': LSS_PAPER, 'fcos3d': PAPER}, samples=samples)
    for line in paper_pipeline_report(results, step_ms):
        print(line)


if __name__ == '__main__':
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--repeats', type=int, default=5)
    parser.add_argument('--only', choices=('render', 'featurizer', 'pipeline',
                                           'paper_pipeline', 'bev_pool', 'lss', 'map'))
    parser.add_argument('--data-root', help='prepared SynthTown world (pipeline benchmark)')
    parser.add_argument('--samples', type=int, default=120, help='pipeline benchmark')
    parser.add_argument('--map-drives', type=int, default=60, help='map benchmark')
    parser.add_argument('--map-frames', type=int, default=200,
                        help='map benchmark: keyframes per drive')
    parser.add_argument('--paper-hw', type=int, nargs=2, default=(384, 800),
                        help='input of the paper-sized (R101-DCN) featurizer run')
    parser.add_argument('--paper-repeats', type=int, default=2)
    parser.add_argument('--paper-samples', type=int, default=10,
                        help='paper_pipeline: timed samples per worker variant')
    parser.add_argument('--step-ms', type=float, nargs='+',
                        help='paper_pipeline: training step times (ms) to size the workers '
                             'for (default: estimated from the paper\'s 70.78 ms inference)')
    a = parser.parse_args()
    if a.only == 'pipeline' and not a.data_root:
        parser.error('--only pipeline needs --data-root')
    if a.only in (None, 'render'):
        print_render(a.repeats)
    if a.only in (None, 'featurizer'):
        for hw in ((96, 128), (384, 800)):
            print_featurizer('SynthTown config (R18 image backbone, R18 + FPN depth branch)',
                             SYNTHTOWN, hw, a.repeats)
            print_featurizer('SynthTown config, compact depth branch (traversal statistics, '
                             'one half-width R18 + FPN)', SYNTHTOWN, hw, a.repeats, 'compact')
            print_featurizer('SynthTown config, compact depth branch on depth maps pooled x2',
                             SYNTHTOWN, hw, a.repeats, 'compact_stride2')
            print_featurizer('SynthTown config, compact_lite depth branch (maps pooled x2, '
                             'one quarter-width R18 + FPN)', SYNTHTOWN, hw, a.repeats,
                             'compact_lite')
            print_featurizer('SynthTown config, compact_lite_s2d depth branch (full-'
                             'resolution statistics, space to depth x2, the same CNN)',
                             SYNTHTOWN, hw, a.repeats, 'compact_lite_s2d')
        print_featurizer('paper-sized config (R101-caffe-DCN image backbone, R18 + FPN '
                         'depth branch)', PAPER, tuple(a.paper_hw), a.paper_repeats)
    if a.only in (None, 'bev_pool'):
        print_bev_pool(a.repeats)
    if a.only in (None, 'lss'):
        print_lss('SynthTown CPU config (R18, 59 bins)', LSS_SYNTHTOWN, (96, 128), a.repeats)
        print_lss('paper-sized config (Swin-T, 118 bins)', LSS_PAPER, tuple(a.paper_hw),
                  a.paper_repeats)
    if a.only in (None, 'map'):
        print_map(a.data_root, a.map_drives, a.map_frames)
    if a.only in (None, 'paper_pipeline'):
        print_paper_pipeline(a.paper_samples, a.step_ms)
    if a.only in (None, 'pipeline') and a.data_root:
        print_pipeline(a.data_root, a.samples)
