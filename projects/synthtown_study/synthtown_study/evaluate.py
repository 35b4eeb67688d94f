"""Evaluating one trained model under several test-time settings without a Runner per run.

The model is built and loaded once (``asyncdepth_plugin.engine.load_model``);
:func:`evaluate_model` builds the config's test dataloader and evaluator (shorthands
already expanded) and runs what mmengine's TestLoop runs (``test_step``, ``process``,
``evaluate``), with a progress bar.
"""
import copy
import os.path as osp
from typing import List, Optional

import torch
from mmdet3d.registry import DATASETS
from mmengine.config import Config
from mmengine.evaluator import Evaluator
from mmengine.runner import Runner
from tqdm import tqdm

from .comparison import load_metrics

__all__ = ['evaluate_model', 'frame_subset']


def frame_subset(dataset_cfg: dict, frame_stride: int) -> List[int]:
    """Sample indices of every ``frame_stride``-th frame, all of its samples (cameras).

    The metric scores whole frames: a frame with some of its cameras missing would count
    the ground truth of the others as misses.
    """
    dataset = DATASETS.build(dict(copy.deepcopy(dataset_cfg), pipeline=[]))
    rank, keep = {}, []
    for i in range(len(dataset)):
        idx = dataset.get_data_info(i)['sample_idx']
        rank.setdefault(idx, len(rank))
        if rank[idx] % frame_stride == 0:
            keep.append(i)
    return keep


def evaluate_model(model: torch.nn.Module, cfg: Config, out_dir: str, method: str = 'model',
                   max_samples: Optional[int] = None, frame_stride: int = 1,
                   progress: bool = True) -> dict:
    """Run ``cfg.test_dataloader`` through ``model`` and score it with
    ``cfg.test_evaluator`` (an AsyncDepthDetMetric, whose report goes to ``out_dir``).

    Args:
        model: A loaded model (:func:`load_model`).
        cfg: The config, shorthands already expanded (its ``test_evaluator.ann_file`` set).
        out_dir: Where the metric writes metrics.json / metrics.md / curves.
        method: Row label of the metric's tables.
        max_samples: Evaluate the first samples only (tests; in monocular mode pass a
            multiple of the cameras per frame).
        frame_stride: Evaluate every ``frame_stride``-th frame (all of its cameras).
        progress: Show a progress bar.

    Returns:
        dict: the results dict of the metric's ``metrics.json``.
    """
    loader_cfg = copy.deepcopy(cfg.test_dataloader)
    loader_cfg.update(persistent_workers=False)
    if frame_stride > 1:
        loader_cfg.dataset['indices'] = frame_subset(loader_cfg.dataset, frame_stride)
    if max_samples is not None:
        indices = loader_cfg.dataset.get('indices')
        loader_cfg.dataset['indices'] = (int(max_samples) if indices is None else
                                         list(indices)[:int(max_samples)])
    loader = Runner.build_dataloader(loader_cfg)
    ev_cfg = dict(copy.deepcopy(cfg.test_evaluator), output_dir=out_dir, method_name=method)
    evaluator = Evaluator(ev_cfg)
    evaluator.dataset_meta = loader.dataset.metainfo
    model.eval()
    with torch.no_grad():
        for batch in tqdm(loader, desc=method, unit='sample', disable=not progress,
                          leave=False):
            evaluator.process(data_samples=model.test_step(batch), data_batch=batch)
    evaluator.evaluate(len(loader.dataset))
    return load_metrics(osp.join(out_dir, 'metrics.json'))
