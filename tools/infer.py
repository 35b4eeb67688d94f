"""Run a trained detector on one held-out drive, frame by frame, and write what it saw.

    python tools/infer.py CONFIG CHECKPOINT --map MAP_DIR --drive SCENE --out OUT_DIR
        [--baseline BASELINE_CONFIG BASELINE_CHECKPOINT] [--camera CAM_FRONT]
        [--max-frames N] [--cfg-options data_root=DATA/] [--still FRAME.png]
        [--score-thr 0.3] [--overwrite]

Writes OUT_DIR/SCENE.predictions.json (one file per drive: the boxes from --score-thr up
and, per frame, how many past traversals it used) and OUT_DIR/SCENE.mp4 (a GIF where no
MP4 encoder is available; the caption gives each frame's traversal count) and prints the
per-stage latency (map query, depth rendering, model). The map comes from
tools/build_map.py; baseline configs need none.

Before any work it refuses an --out that is a file, cannot be written, or holds this
drive's outputs of an earlier run (unless --overwrite), a checkpoint of another model (as
tools/test.py does, naming the checkpoint), a non-finite pose or timestamp (naming the
frame) and a map that cannot answer any frame of the drive (another place, or a time
before every mapped drive); frames without a traversal are counted and warned about.
"""
import argparse
import json
import sys

from mmengine.config import DictAction

import asyncdepth_plugin  # noqa: F401
from asyncdepth_plugin.apis import check_drive_out_dir, run_drive
from asyncdepth_plugin.engine import load_config
from asyncdepth_plugin.engine.checkpoint_match import CheckpointMismatchError


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('config')
    p.add_argument('checkpoint')
    p.add_argument('--map', help='traversal map folder (AsyncDepth configs)')
    p.add_argument('--drive', required=True, help='scene name of a test drive')
    p.add_argument('--out', required=True)
    p.add_argument('--baseline', nargs=2, metavar=('CONFIG', 'CHECKPOINT'))
    p.add_argument('--camera')
    p.add_argument('--max-frames', type=int)
    p.add_argument('--fps', type=float, default=5.0)
    p.add_argument('--still', help='also save the middle frame as this PNG')
    p.add_argument('--device')
    p.add_argument('--score-thr', type=float, default=0.3,
                   help='boxes from this score up, in the video and in the JSON')
    p.add_argument('--overwrite', action='store_true',
                   help="replace this drive's outputs of an earlier run in --out")
    p.add_argument('--max-boxes', type=int, default=30, help='boxes drawn per model')
    p.add_argument('--cfg-options', nargs='+', action=DictAction)
    a = p.parse_args(argv)
    try:
        check_drive_out_dir(a.out, a.drive, a.overwrite, a.still)
        cfg = load_config(a.config, a.cfg_options)
        baseline = None if a.baseline is None else (load_config(a.baseline[0], a.cfg_options),
                                                     a.baseline[1])
        res = run_drive(cfg, a.checkpoint, a.map, a.drive, a.out, baseline=baseline,
                        camera=a.camera, max_frames=a.max_frames, fps=a.fps, device=a.device,
                        still=a.still, score_thr=a.score_thr, max_boxes=a.max_boxes,
                        overwrite=a.overwrite)
    except (OSError, ValueError, KeyError, CheckpointMismatchError) as e:
        print(f'infer: error: {e}', file=sys.stderr)
        return 2
    for name in ('latency', 'baseline_latency'):
        if name in res:
            print(f'{name.replace("_", " ")} per frame (ms):')
            for stage, v in res[name].items():
                print(f"  {stage:9s} mean {v['mean']:8.1f}  p50 {v['p50']:8.1f}  "
                      f"p95 {v['p95']:8.1f}")
    if res['frames_without_traversals']:
        print(f"warning: {res['frames_without_traversals']} of {res['frames']} frames had no "
              'past traversal: is the map of this place?', file=sys.stderr)
    print(json.dumps({k: res[k] for k in ('video', 'predictions', 'frames',
                                          'frames_without_traversals')}))
    return 0


if __name__ == '__main__':
    sys.exit(main())
