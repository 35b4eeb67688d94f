"""Figure 1 (past-traversal depth over the image) and Figure S1 (ground truth and
predictions, image and BEV, baseline and AsyncDepth side by side) for test samples.

    python tools/visualize.py ASYNCDEPTH_CONFIG [--checkpoint CKPT]
        [--baseline-config CONFIG --baseline-checkpoint CKPT]
        [--index I [I ...]] [--out DIR] [--score-thr 0.3] [--cfg-options k=v ...]

Without checkpoints only Figure 1 is drawn. The config's knobs apply
(e.g. --cfg-options data_root=work_dirs/demo/data/).
"""
import argparse
import copy
import os.path as osp

import torch
from mmengine.config import Config, DictAction

import asyncdepth_plugin  # noqa: F401  (registers components, applies compat shims)
from asyncdepth_plugin.apis.evaluate import load_model
from asyncdepth_plugin.apis.knobs import apply_knobs
from asyncdepth_plugin.visualization import (
    build_test_dataset,
    draw_depth_overlay,
    draw_detections,
    prepare_sample,
)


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
    cfg = Config.fromfile(path)
    if options:
        cfg.merge_from_dict(copy.deepcopy(options))
    return apply_knobs(cfg)


def main(argv=None):
    a = parse_args(argv)
    if bool(a.baseline_config) != bool(a.baseline_checkpoint):
        raise SystemExit('--baseline-config and --baseline-checkpoint go together')
    cfg = _cfg(a.config, a.cfg_options)
    models = {}
    if a.baseline_config:
        models['baseline'] = (_cfg(a.baseline_config, a.cfg_options), a.baseline_checkpoint)
    if a.checkpoint:
        models['AsyncDepth'] = (cfg, a.checkpoint)
    loaded = {k: (c, load_model(c, ck)) for k, (c, ck) in models.items()}
    files = []
    datasets = {id(c): build_test_dataset(c) for c, _ in [(cfg, None)] + list(loaded.values())}
    for i in a.index:
        s = prepare_sample(cfg, i, datasets[id(cfg)])
        what = f'sample {s["sample_idx"]}, {osp.basename(str(s["img_path"]))}'
        if 'past_depth' not in s:
            raise SystemExit(f'{a.config}: its test pipeline renders no past_depth')
        files.append(draw_depth_overlay(s['img'], s['past_depth'], s['past_mask'],
                                        osp.join(a.out, f'sample{i:05d}_fig1_depth.png'),
                                        title=f'Past-traversal depth maps ({what})'))
        if not loaded:
            continue
        preds = {}
        for name, (c, model) in loaded.items():
            batch = s['batch'] if c is cfg else prepare_sample(c, i, datasets[id(c)])['batch']
            with torch.no_grad():
                res = model.test_step(batch)[0].pred_instances_3d
            preds[name] = (res.bboxes_3d.tensor.cpu()[:, :7].numpy(), res.scores_3d.cpu().numpy())
        files.append(draw_detections(s['img'], s['cam2img'], s['gt'], preds,
                                     osp.join(a.out, f'sample{i:05d}_figS1_detections.png'),
                                     score_thr=a.score_thr, title=f'Detections ({what})'))
    print('written:\n' + '\n'.join('  ' + f for f in files))


if __name__ == '__main__':
    main()
