"""``PastDepthVisualizationHook``: hands each sample's past depth maps to the visualizer.

mmdet3d's ``Det3DVisualizationHook`` gives the visualizer the image (read from
``img_path``) and the model's output sample only; the past depth maps are model inputs
(``data_batch['inputs']``). This hook runs just before it (priority ``ABOVE_NORMAL``) and
sets them on each output sample (``past_depth`` / ``past_mask``), which
:class:`~.visualizer.AsyncDepthLocalVisualizer` draws in its past-depth panel. Baseline
samples have none (the panel says so).

It also makes the stock hook's ``test_out_dir`` (``tools/test.py --show-dir``) absolute
once, below the run's ``work_dir/<timestamp>/`` as mmdet3d places it: the stock hook
re-joins a relative folder at every iteration, nesting it one level deeper per sample.
"""
import os.path as osp
from typing import Optional, Sequence

from mmdet3d.engine.hooks import Det3DVisualizationHook
from mmdet3d.registry import HOOKS
from mmdet3d.structures import Det3DDataSample
from mmengine.hooks import Hook
from mmengine.runner import Runner

__all__ = ['PastDepthVisualizationHook', 'attach_past_depth']


def attach_past_depth(data_batch: Optional[dict], outputs: Sequence[Det3DDataSample]) -> None:
    """Set ``past_depth`` / ``past_mask`` of ``data_batch['inputs']`` (one entry per
    sample, as the dataloader collates them) on the output samples, when present."""
    inputs = (data_batch or {}).get('inputs', {})
    depth, mask = inputs.get('past_depth'), inputs.get('past_mask')
    if depth is None:
        return
    for i, sample in enumerate(outputs):
        if i < len(depth):
            sample.set_field(depth[i], 'past_depth')
            if mask is not None:
                sample.set_field(mask[i], 'past_mask')


@HOOKS.register_module()
class PastDepthVisualizationHook(Hook):
    """Put each test / validation sample's past depth maps on the model's output
    samples, for the visualization hook that runs after it."""

    priority = 'ABOVE_NORMAL'

    def before_test(self, runner: Runner) -> None:
        for hook in runner.hooks:
            out = getattr(hook, 'test_out_dir', None)
            if isinstance(hook, Det3DVisualizationHook) and out and not osp.isabs(out):
                hook.test_out_dir = osp.abspath(osp.join(runner.work_dir, runner.timestamp,
                                                         out))

    def after_val_iter(self, runner: Runner, batch_idx: int, data_batch: dict = None,
                       outputs: Sequence[Det3DDataSample] = ()) -> None:
        attach_past_depth(data_batch, outputs)

    def after_test_iter(self, runner: Runner, batch_idx: int, data_batch: dict = None,
                        outputs: Sequence[Det3DDataSample] = ()) -> None:
        attach_past_depth(data_batch, outputs)
