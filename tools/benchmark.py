"""Print the project's benchmarks (ratios against references measured in the same run).

    python tools/benchmark.py [--points 1000000] [--repeats 5]
"""
import argparse

from asyncdepth_plugin.benchmarks import bench_render

if __name__ == '__main__':
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--points', type=int, default=1_000_000)
    parser.add_argument('--repeats', type=int, default=5)
    a = parser.parse_args()
    r = bench_render(a.points, repeats=a.repeats)
    print(f"render_depth: {r['points']} points, {r['cameras']} cameras at "
          f"{r['hw'][0]}x{r['hw'][1]}, {r['threads']} thread, best of {a.repeats}")
    print(f"  numpy z-buffer (np.maximum.at): {r['numpy_ms']:8.1f} ms")
    print(f"  ops.render_depth (torch):       {r['render_depth_ms']:8.1f} ms")
    print(f"  speed-up: {r['speedup']:.1f}x; same filled pixels: {r['same_pixels']}; "
          f"max |difference|: {r['max_abs_diff']:.2e} m ({r['filled_pixels']} filled pixels)")
