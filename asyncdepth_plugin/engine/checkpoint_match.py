"""Refusing a checkpoint of another model before anything runs on it.

mmengine loads ``load_from`` (``tools/test.py CKPT``, fine-tuning, ``--resume``)
non-strictly: the weights a checkpoint lacks keep their random init, those the model lacks
are dropped, a tensor of another shape is skipped, and the only trace is a "do not match
exactly" among the log lines. A baseline checkpoint on the AsyncDepth config runs with a
random depth branch and random widened head convolutions; the other way round the depth
branch is dropped.

:class:`CheckpointMatchHook` (in the plugin's default runtime) compares the loaded
checkpoint with the model when it is loaded (``after_load_checkpoint``, before the
weights are copied and before any loop starts) and raises an error naming the groups of
missing and unexpected keys and the tensors of other shapes. Warm-starting on purpose
(e.g. AsyncDepth from a baseline with ``load_from``) is allowed with
``allow_partial_checkpoint=True`` in the config (``--cfg-options
allow_partial_checkpoint=True``): the same groups are then logged as a warning, saying
which start from random init.
"""
import re
from collections import OrderedDict
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

from mmdet3d.registry import HOOKS
from mmengine.hooks import Hook
from mmengine.model import is_model_wrapper
from mmengine.runner import Runner

__all__ = ['CheckpointMatchHook', 'CheckpointMismatchError', 'compare_state_dicts',
           'group_keys']


class CheckpointMismatchError(RuntimeError):
    """A checkpoint whose weights are not those of the model."""


def group_keys(keys: Sequence[str], universe: Sequence[str]) -> List[str]:
    """``keys`` summarised by the shortest dotted prefixes all of whose keys in
    ``universe`` are in ``keys``: ``['depth_featurizer.* (122 keys)', 'neck.lateral.0.w']``.
    """
    keys = sorted(set(keys))
    chosen = set(keys)
    by_prefix: Dict[str, List[str]] = {}
    for k in universe:
        parts = k.split('.')
        for n in range(1, len(parts)):
            by_prefix.setdefault('.'.join(parts[:n]), []).append(k)
    out, done = [], set()
    for k in keys:
        if k in done:
            continue
        parts = k.split('.')
        for n in range(1, len(parts) + 1):
            prefix = '.'.join(parts[:n])
            members = by_prefix.get(prefix, [k]) if n < len(parts) else [k]
            if all(m in chosen for m in members):
                if n < len(parts) and len(members) > 1:
                    out.append(f'{prefix}.* ({len(members)} keys)')
                else:
                    out.append(k)
                done.update(members)
                break
    return out


def compare_state_dicts(model_sd: Mapping, ckpt_sd: Mapping,
                        revise_keys: Sequence[Tuple[str, str]] = ((r'^module\.', ''), )
                        ) -> Tuple[List[str], List[str], List[str]]:
    """(missing groups, unexpected groups, shape mismatches) of checkpoint weights
    ``ckpt_sd`` against the model's ``model_sd`` (mmengine's ``revise_keys`` applied)."""
    revised = OrderedDict()
    for k, v in ckpt_sd.items():
        for p, r in revise_keys:
            k = re.sub(p, r, k)
        revised[k] = v
    missing = [k for k in model_sd if k not in revised]
    unexpected = [k for k in revised if k not in model_sd]
    shapes = []
    for k, v in revised.items():
        if k in model_sd and hasattr(v, 'shape') and hasattr(model_sd[k], 'shape') and \
                tuple(v.shape) != tuple(model_sd[k].shape):
            shapes.append(f'{k}: checkpoint {tuple(v.shape)}, model '
                          f'{tuple(model_sd[k].shape)}')
    return group_keys(missing, list(model_sd)), group_keys(unexpected, list(revised)), shapes


def describe_mismatch(missing: List[str], unexpected: List[str], shapes: List[str]) -> str:
    parts = []
    if missing:
        parts.append('missing in the checkpoint (would start from random init): ' +
                     ', '.join(missing))
    if unexpected:
        parts.append('in the checkpoint but not in the model (would be dropped): ' +
                     ', '.join(unexpected))
    if shapes:
        parts.append('of another shape (would start from random init): ' + '; '.join(shapes))
    return '; '.join(parts)


@HOOKS.register_module()
class CheckpointMatchHook(Hook):
    """Refuse a loaded checkpoint whose weights do not match the model's.

    Args:
        allow_partial (bool, optional): Load it anyway, logging what starts from random
            init and what is dropped. None (default): the config's
            ``allow_partial_checkpoint`` (False when absent).
    """

    priority = 'VERY_HIGH'

    def __init__(self, allow_partial: Optional[bool] = None) -> None:
        self.allow_partial = allow_partial

    def after_load_checkpoint(self, runner: Runner, checkpoint: dict) -> None:
        model = runner.model.module if is_model_wrapper(runner.model) else runner.model
        weights = checkpoint.get('state_dict', checkpoint)
        missing, unexpected, shapes = compare_state_dicts(model.state_dict(), weights)
        if not (missing or unexpected or shapes):
            return
        allow = self.allow_partial
        if allow is None:
            allow = bool(runner.cfg.get('allow_partial_checkpoint', False))
        source = runner._load_from if isinstance(getattr(runner, '_load_from', None),
                                                 str) else 'the checkpoint'
        what = describe_mismatch(missing, unexpected, shapes)
        if allow:
            runner.logger.warning(f'Loading {source} partially (allow_partial_checkpoint): '
                                  f'{what}')
            return
        raise CheckpointMismatchError(
            f'checkpoint {source} is not a checkpoint of this model ({type(model).__name__}'
            f'): {what}. Is it the checkpoint of the other config (baseline vs AsyncDepth)? '
            'To warm-start from it on purpose, set allow_partial_checkpoint=True '
            '(--cfg-options allow_partial_checkpoint=True): what is listed above then starts '
            'from random init or is dropped')
