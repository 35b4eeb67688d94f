"""The SynthTown study, from nothing to docs-ready tables (resumable at any stage).

    python -m projects.synthtown_study.tools.study --format lyft --seed 0 --out DIR
        [--pair fcos3d BASELINE ASYNCDEPTH] [--variant fcos3d NAME CONFIG]
        [--preset study] [--drives N] [--detectors fcos3d lss] [--iters N]
        [--train-seed S] [--baseline-seeds S ...] [--test-history any past]
        [--figures 3] [--eval-frame-stride K] [--no-ablation] [--cfg-options KEY=VALUE ...]

Every run is a config file: ``--pair`` names a detector's baseline and AsyncDepth configs
(the study's are in projects/synthtown_study/configs/), ``--variant`` one more AsyncDepth
config of that detector; without ``--pair``, ``--detectors`` picks the library's CPU
pairs. Generates SynthTown, prepares it, trains the baseline and AsyncDepth (and each
variant) with the same schedule and seed (the baseline again with each extra seed),
evaluates them on the held-out split (again on its past-only history, by bucket of
earlier drives), gives every gain over the baseline with a 95 % paired bootstrap interval
over the test scenes, runs the test-time ablations, draws Figure 1 / S1, and writes
DIR/results.md and DIR/results.json.
Run it again after a kill: finished stages are skipped, trainings resume.
"""
if __package__ in (None, ''):
    raise SystemExit('run it as a module from the repository root: '
                     'python -m projects.synthtown_study.tools.study ...')
import argparse
import warnings

warnings.filterwarnings('ignore', message='pkg_resources is deprecated')  # the stack's notice

from mmengine.config import DictAction  # noqa: E402

import asyncdepth_plugin  # noqa: F401,E402  (registers components, applies compat shims)
from projects.synthtown_study.synthtown_study.console import quiet_python_warnings  # noqa: E402
from projects.synthtown_study.synthtown_study.study import (  # noqa: E402
    DETECTOR_CONFIGS,
    LIBRARY_CONFIGS,
    TEST_HISTORIES,
    run_study,
)


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('--preset', default='study',
                   help="SynthTown preset: tiny, demo (one route a region), study (four: the "
                        "report's world, the default), bench")
    p.add_argument('--format', default='lyft', choices=['lyft', 'ithaca365'])
    p.add_argument('--seed', type=int, default=0, help='world seed')
    p.add_argument('--drives', type=int,
                   help="drives of every route (default: the preset's); the Ithaca365 layout "
                        'holds out the latest quarter, so training samples have the rest '
                        'minus one as past traversals')
    p.add_argument('--out', required=True, help='output folder')
    p.add_argument('--detectors', nargs='+', default=['fcos3d'], choices=sorted(DETECTOR_CONFIGS))
    p.add_argument('--iters', type=int, help='training iterations (default: the configs\')')
    p.add_argument('--pair', nargs=3, action='append', default=[],
                   metavar=('DETECTOR', 'BASELINE', 'ASYNCDEPTH'),
                   help='a detector name and its baseline and AsyncDepth config files '
                        '(repeatable; in place of --detectors)')
    p.add_argument('--variant', nargs=3, action='append', default=[],
                   metavar=('DETECTOR', 'NAME', 'CONFIG'),
                   help='one more AsyncDepth config of a detector, as the row '
                        '<DETECTOR>-asyncdepth-<NAME> (repeatable)')
    p.add_argument('--train-seed', type=int, default=0)
    p.add_argument('--baseline-seeds', type=int, nargs='+', default=[],
                   help='extra training seeds of the baseline, as rows <detector>-seed<S> '
                        '(the seed spread)')
    p.add_argument('--asyncdepth-seeds', type=int, nargs='+', default=[],
                   help='extra training seeds of the AsyncDepth config, as rows '
                        '<detector>-asyncdepth-seed<S>, each compared with the baseline of '
                        'its seed (from --baseline-seeds) where there is one')
    p.add_argument('--test-history', nargs='+', default=['any'], choices=TEST_HISTORIES,
                   help="test samples' traversal history: any (the paper's protocol), past "
                        '(only earlier drives, every test sample kept, also those with none; '
                        'the same checkpoints evaluated again, with mAP per bucket of earlier '
                        'drives)')
    p.add_argument('--figures', type=int, default=3, help='test samples drawn (0: none)')
    p.add_argument('--max-eval-samples', type=int, help='evaluate the first N samples only')
    p.add_argument('--eval-frame-stride', type=int, default=1,
                   help='evaluate every N-th test frame (all its cameras)')
    p.add_argument('--no-ablation', action='store_true', help='skip the test-time ablations')
    p.add_argument('--workers', type=int, default=2, help='world generation processes')
    p.add_argument('--cfg-options', nargs='+', action=DictAction, default={},
                   help='data and schedule options for every run, e.g. '
                        'default_hooks.checkpoint.max_keep_ckpts=12 (the model is the config\'s)')
    return p.parse_args(argv)


def main(argv=None):
    a = parse_args(argv)
    quiet_python_warnings()
    variants = {}
    for det, name, config in a.variant:
        variants.setdefault(det, {})[name] = config
    pairs = {det: (base, ad) for det, base, ad in a.pair} or None
    res = run_study(a.out, preset=a.preset, fmt=a.format, seed=a.seed, drives=a.drives,
                    detectors=a.detectors, pairs=pairs, iters=a.iters, variants=variants,
                    train_seed=a.train_seed, max_eval_samples=a.max_eval_samples,
                    eval_frame_stride=a.eval_frame_stride,
                    ablation_cells=[] if a.no_ablation else None, options=a.cfg_options,
                    figures=a.figures, workers=a.workers, configs_dir=LIBRARY_CONFIGS,
                    baseline_seeds=a.baseline_seeds, asyncdepth_seeds=a.asyncdepth_seeds,
                    test_histories=a.test_history)
    print(open(res['results']).read())
    print('written:')
    for path in [res['results'], res['json']] + list(res['ablation'].values()) + res['figures']:
        print('  ' + path)


if __name__ == '__main__':
    main()
