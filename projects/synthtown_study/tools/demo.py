"""The README's main job: does AsyncDepth help? Baseline vs +AsyncDepth FCOS3D on SynthTown.

1. generates SynthTown (preset study, Lyft layout, seed 0; previews in
   ``WORK/data/synthtown-lyft/preview``) and prepares it like real Lyft;
2. trains the baseline FCOS3D and FCOS3D + AsyncDepth (the compact depth branch) with the
   same schedule and seed, from random init (the study, ``run_study``, with the settings
   below);
3. evaluates both on the held-out region with the paper's metric, prints them side by
   side, and draws Figure 1 / S1 for a few test samples;
4. maps the test region's drives (a traversal map) and writes a video of one test drive
   (``WORK/drive/<scene>.mp4`` and ``<scene>.predictions.json``, as tools/infer.py does): the
   AsyncDepth model's boxes beside the baseline's, the past depth, the BEV.

Every stage is resumable: run it again after a kill and it continues.

    python -m projects.synthtown_study.tools.demo [--work-dir WORK] [--iters N] [--seed S]
        [--train-seed S]
"""
if __package__ in (None, ''):
    raise SystemExit('run it as a module from the repository root: '
                     'python -m projects.synthtown_study.tools.demo ...')
import argparse
import os.path as osp
import time
import warnings

warnings.filterwarnings('ignore', message='pkg_resources is deprecated')  # the stack's notice

import asyncdepth_plugin  # noqa: F401,E402  (registers components, applies compat shims)
from projects.synthtown_study.synthtown_study.console import (  # noqa: E402
    quiet_python_warnings,
    say,
)
from projects.synthtown_study.synthtown_study.study import (  # noqa: E402
    STUDY_CONFIGS,
    run_study,
    study_paths,
)
from projects.synthtown_study.synthtown_study.watch import watch_test_drive  # noqa: E402

# The demo's pair (projects/synthtown_study/configs): the library's CPU FCOS3D and its
# AsyncDepth twin with the compact depth branch (one CNN on per-pixel traversal statistics),
# cars and pedestrians (the rare Lyft classes have a handful of test boxes), 1600 iterations.
# The 'study' world: the demo preset's small sensors, four routes per region (on the
# one-route demo world both models learn the route by heart: the SynthTown study report);
# every 8th test frame evaluated.
_NAME = 'r18-scratch_fpn_head-gn_1xb4-1600it_synthtown-lyft-2cls-mono3d.py'
DEMO_PAIR = (osp.join(STUDY_CONFIGS, 'fcos3d', f'fcos3d_{_NAME}'),
             osp.join(STUDY_CONFIGS, 'asyncdepth', f'fcos3d-asyncdepth_{_NAME}'))
DEMO = dict(preset='study', fmt='lyft', eval_frame_stride=8, ablation_cells=[], figures=2,
            workers=2, pairs=dict(fcos3d=DEMO_PAIR))


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('--work-dir', default='work_dirs/demo')
    p.add_argument('--iters', type=int, help="training iterations (default: the configs' 1600)")
    p.add_argument('--seed', type=int, default=0, help='world seed')
    p.add_argument('--train-seed', type=int, default=0)
    p.add_argument('--drive-frames', type=int, default=40, help='frames of the drive video')
    return p.parse_args(argv)


def main(argv=None):
    a = parse_args(argv)
    quiet_python_warnings()
    say(f'demo in {a.work_dir}: SynthTown, baseline FCOS3D and FCOS3D + AsyncDepth, their '
        'metrics and a test drive; the full logs of each training go to '
        f'{osp.join(a.work_dir, "train", "<run>")}')
    start = time.time()
    kw = dict(DEMO, iters=a.iters)
    res = run_study(a.work_dir, seed=a.seed, train_seed=a.train_seed, **kw)
    paths = study_paths(a.work_dir, 'lyft')
    say('mapping the test drives and filming one with both models')
    drive = watch_test_drive(paths['world'], paths['prepared'],
                             res['configs']['fcos3d-asyncdepth'],
                             res['checkpoints']['fcos3d-asyncdepth'],
                             osp.join(a.work_dir, 'drive'), res['configs']['fcos3d'],
                             res['checkpoints']['fcos3d'], max_frames=a.drive_frames)
    print('Drive latency per frame:')
    for stage, v in drive['latency'].items():
        print(f"  {stage:9s} {v['mean']:8.1f} ms a frame (mean), p95 {v['p95']:8.1f} ms")
    print()
    print(open(res['results']).read())
    print(f'demo finished in {(time.time() - start) / 60:.1f} min. Written:')
    for p in [res['results'], res['json'], osp.join(paths['world'], 'preview'),
              osp.join(paths['eval'], 'fcos3d', 'metrics.md'),
              osp.join(paths['eval'], 'fcos3d-asyncdepth', 'metrics.md')] + res['figures'] + [
                  drive['video'], drive['predictions']]:
        print('  ' + p)


if __name__ == '__main__':
    main()
