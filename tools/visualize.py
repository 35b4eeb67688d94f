"""Figure 1 (past-traversal depth over the image) and Figure S1 (ground truth and
predictions, image and BEV, baseline and AsyncDepth side by side) for test samples.

    python tools/visualize.py ASYNCDEPTH_CONFIG [--checkpoint CKPT]
        [--baseline-config CONFIG --baseline-checkpoint CKPT]
        [--index I [I ...]] [--out DIR] [--score-thr 0.3] [--cfg-options k=v ...]

Without checkpoints only Figure 1 is drawn. --cfg-options takes the
shorthands too (e.g. --cfg-options data_root=work_dirs/demo/data/).
"""
import argparse
import copy

from mmengine.config import DictAction

import asyncdepth_plugin  # noqa: F401  (registers components, applies compat shims)
from asyncdepth_plugin.engine import load_config, load_model
from asyncdepth_plugin.visualization import draw_sample_figures


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('config', help='an AsyncDepth config')
    p.add_argument('--checkpoint')
    p.add_argument('--baseline-config')
    p.add_argument('--baseline-checkpoint')
    p.add_argument('--index', type=int, nargs='+', default=[0], help='test sample indices')
    p.add_argument('--out', default='work_dirs/figures')
    p.add_argument('--score-thr', type=float, default=0.3)
    p.add_argument('--cfg-options', nargs='+', action=DictAction)
    return p.parse_args(argv)


def _cfg(path, options):
    return load_config(path, copy.deepcopy(options))


def main(argv=None):
    a = parse_args(argv)
    if bool(a.baseline_config) != bool(a.baseline_checkpoint):
        raise SystemExit('--baseline-config and --baseline-checkpoint go together')
    cfg = _cfg(a.config, a.cfg_options)
    models = {}
    if a.baseline_config:
        base = _cfg(a.baseline_config, a.cfg_options)
        models['baseline'] = (base, load_model(base, a.baseline_checkpoint))
    if a.checkpoint:
        models['AsyncDepth'] = (cfg, load_model(cfg, a.checkpoint))
    files = draw_sample_figures(cfg, models, a.out, indices=a.index, score_thr=a.score_thr)
    print('written:\n' + '\n'.join('  ' + f for f in files))


if __name__ == '__main__':
    main()
