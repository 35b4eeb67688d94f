"""Print the project's benchmarks (ratios against references measured in the same run).

    python tools/benchmark.py [--points 1000000] [--repeats 5] [--skip-render]
"""
import argparse
import os.path as osp

from asyncdepth_plugin.benchmarks import bench_featurizer, bench_render

CONFIG = osp.join(osp.dirname(osp.abspath(__file__)), '..', 'configs', 'asyncdepth',
                  'fcos3d-asyncdepth_r18_fpn_head-gn_1xb2-40it_synthtown-lyft-mono3d.py')

if __name__ == '__main__':
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--points', type=int, default=1_000_000)
    parser.add_argument('--repeats', type=int, default=5)
    parser.add_argument('--skip-render', action='store_true')
    a = parser.parse_args()
    for hw in ((96, 128), (384, 800)):
        f = bench_featurizer(CONFIG, img_hw=hw, repeats=a.repeats)
        print(f"featurizer overhead, SynthTown FCOS3D+AsyncDepth config (R18 image and depth "
              f"backbones), one image {hw[0]}x{hw[1]}, {f['num_traversals']} traversals, "
              f"{f['threads']} thread, best of {a.repeats}:")
        print(f"  without AsyncDepth: {f['without_ms']:8.1f} ms; with: {f['with_ms']:8.1f} ms; "
              f"overhead {f['overhead_ms']:.1f} ms ({f['overhead_pct']:+.0f} %)")
    if a.skip_render:
        raise SystemExit(0)
    r = bench_render(a.points, repeats=a.repeats)
    print(f"render_depth: {r['points']} points, {r['cameras']} cameras at "
          f"{r['hw'][0]}x{r['hw'][1]}, {r['threads']} thread, best of {a.repeats}")
    print(f"  numpy z-buffer (np.maximum.at): {r['numpy_ms']:8.1f} ms")
    print(f"  ops.render_depth (torch):       {r['render_depth_ms']:8.1f} ms")
    print(f"  speed-up: {r['speedup']:.1f}x; same filled pixels: {r['same_pixels']}; "
          f"max |difference|: {r['max_abs_diff']:.2e} m ({r['filled_pixels']} filled pixels)")
