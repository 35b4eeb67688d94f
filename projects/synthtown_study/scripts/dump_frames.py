"""Run a checkpoint on every STRIDE-th test frame; pickle (gts, preds, classes).
Usage: CONFIG CKPT STRIDE OUT.pkl key=val ..."""
import copy
import pickle
import sys

import torch
from mmengine.config import DictAction
from mmengine.evaluator import Evaluator
from mmengine.runner import Runner
from tqdm import tqdm

import asyncdepth_plugin  # noqa: F401
from asyncdepth_plugin.engine import load_config, load_model
from projects.synthtown_study.synthtown_study.evaluate import frame_subset

config, ckpt, stride, out, *opts = sys.argv[1:]
stride = int(stride)
cfg = load_config(config, {k: DictAction._parse_iterable(v)
                           for k, v in (o.split('=', 1) for o in opts)})
model = load_model(cfg, ckpt).eval()
lc = copy.deepcopy(cfg.test_dataloader); lc.update(persistent_workers=False)
if stride > 1:
    lc.dataset['indices'] = frame_subset(lc.dataset, stride)
loader = Runner.build_dataloader(lc)
ev = Evaluator(dict(copy.deepcopy(cfg.test_evaluator), output_dir='/tmp/dumpframes'))
ev.dataset_meta = loader.dataset.metainfo
with torch.no_grad():
    for batch in tqdm(loader, leave=False):
        ev.process(data_samples=model.test_step(batch), data_batch=batch)
metric = ev.metrics[0]
gts, preds = metric.build_frames(metric.results)
with open(out, 'wb') as f:
    pickle.dump(dict(gts=gts, preds=preds, classes=list(loader.dataset.metainfo['classes'])), f)
print('wrote', out, len(gts), 'frames')
