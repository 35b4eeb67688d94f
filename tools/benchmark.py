"""Print the project's benchmarks (ratios against references measured in the same run).

    python tools/benchmark.py [--repeats 5] [--only render|featurizer]
        [--paper-hw 384 800] [--paper-repeats 2]

Figures are for one CPU thread; docs/benchmarks.md records a run.
"""
import argparse
import os.path as osp
import warnings

warnings.filterwarnings('ignore', message='pkg_resources is deprecated')

from asyncdepth_plugin.benchmarks import (  # noqa: E402
    bench_featurizer,
    bench_render,
    bench_render_chunks,
)

CONFIGS = osp.join(osp.dirname(osp.abspath(__file__)), '..', 'configs', 'asyncdepth')
SYNTHTOWN = osp.join(CONFIGS,
                     'fcos3d-asyncdepth_r18-scratch_fpn_head-gn_1xb4-3000it_synthtown-lyft-mono3d.py')
PAPER = osp.join(CONFIGS,
                 'fcos3d-asyncdepth_r101-caffe-dcn_fpn_head-gn_4xb2-20e_lyft-resplit-mono3d.py')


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


if __name__ == '__main__':
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--repeats', type=int, default=5)
    parser.add_argument('--only', choices=('render', 'featurizer'))
    parser.add_argument('--paper-hw', type=int, nargs=2, default=(384, 800),
                        help='input of the paper-sized (R101-DCN) featurizer run')
    parser.add_argument('--paper-repeats', type=int, default=2)
    a = parser.parse_args()
    if a.only in (None, 'render'):
        print_render(a.repeats)
    if a.only in (None, 'featurizer'):
        for hw in ((96, 128), (384, 800)):
            print_featurizer('SynthTown config (R18 image backbone, R18 + FPN depth branch)',
                             SYNTHTOWN, hw, a.repeats)
            print_featurizer('SynthTown config, compact depth branch (traversal statistics, '
                             'one half-width R18 + FPN)', SYNTHTOWN, hw, a.repeats, 'compact')
        print_featurizer('paper-sized config (R101-caffe-DCN image backbone, R18 + FPN '
                         'depth branch)', PAPER, tuple(a.paper_hw), a.paper_repeats)
