"""Refuse to train a paper-setting config from random weights unless the config says so.

The paper's detectors start from pretrained weights: the image backbone (Swin-T for
Lift-Splat, ResNet-101 caffe for FCOS3D) and, in the AsyncDepth configs, the depth
branch's ResNet-18 (ImageNet, the authors' ``resnet18_v1c``; the paper's ablation puts a
random start at -1.3 mAP). mmengine builds an ``init_cfg=None`` backbone silently from
random weights, and a run of 20 epochs would then measure another model.
:class:`RequirePretrainedHook` (in the paper configs' ``custom_hooks``) stops the run in
``before_run``, before mmengine initialises the weights, unless for every checked backbone
one of these holds:

- its ``init_cfg`` is ``dict(type='Pretrained', checkpoint=PATH)`` and PATH exists (a
  path with a ``scheme://`` prefix is left to mmengine's file backends);
- ``load_from`` is set (e.g. FCOS3D stage 2 from stage 1) or ``resume`` is True;
- the config sets ``allow_random_init = True`` (the command-line form:
  ``--cfg-options allow_random_init=True``).

The checked backbones: the image backbone (``backbone_key``) and, where the model has the
learned depth featurizer (``DepthFeaturizer``), ``depth_featurizer.backbone``. Under
``allow_random_init``, ``load_from`` or ``resume``, a backbone whose checkpoint file is
missing starts from its random initialisation instead of failing in mmengine's loader, and
the log names every backbone that starts random.

It reads the run's config (``runner.cfg``), so it works with mmengine's stock ``Runner``
and the plugin's tools alike.
"""
import logging
import os.path as osp
from typing import Any, List, Optional

from mmdet3d.registry import HOOKS
from mmengine.hooks import Hook
from mmengine.logging import print_log
from mmengine.model import is_model_wrapper

__all__ = ['RequirePretrainedHook', 'checked_backbones', 'missing_checkpoint',
           'pretrained_problem']

DEPTH_BACKBONE = 'depth_featurizer.backbone'
# what belongs at each checked backbone's checkpoint, and the shorthand that sets it
_WHAT = {DEPTH_BACKBONE: ("the authors' ImageNet ResNet-18 (mmcv's open-mmlab://resnet18_v1c, "
                          'resnet18_v1c-b5776b93.pth)', 'depth_featurizer_init=PATH')}


def _get(cfg: Any, dotted: str) -> Any:
    node = cfg
    for part in dotted.split('.'):
        if node is None or not hasattr(node, 'get'):
            return None
        node = node.get(part)
    return node


def _overridden(cfg: Any) -> bool:
    return bool(cfg.get('allow_random_init', False) or cfg.get('load_from')
                or cfg.get('resume'))


def checked_backbones(cfg: Any, backbone_key: str) -> List[str]:
    """The dotted paths under ``model`` that must start from pretrained weights: the image
    backbone and, with the learned depth featurizer, its ResNet."""
    keys = [backbone_key]
    feat = _get(cfg, 'model.depth_featurizer')
    if isinstance(feat, dict) and feat.get('type') == 'DepthFeaturizer' and isinstance(
            feat.get('backbone'), dict):
        keys.append(DEPTH_BACKBONE)
    return keys


def _option_text(key: str) -> str:
    short = _WHAT.get(key, (None, None))[1]
    return (f'--cfg-options model.{key}.init_cfg.type=Pretrained '
            f'model.{key}.init_cfg.checkpoint=PATH' + (f' (or {short})' if short else ''))


def pretrained_problem(cfg: Any, backbone_key: str) -> Optional[str]:
    """Why ``cfg`` would train ``model.<backbone_key>`` from random weights by its config
    (no Pretrained ``init_cfg`` with a checkpoint), or None. The file itself is checked by
    :func:`missing_checkpoint`.

    Args:
        cfg (Config | dict): The run's config.
        backbone_key (str): Dotted path of the backbone under ``model`` (``img_backbone``
            for Lift-Splat, ``backbone`` for FCOS3D, ``depth_featurizer.backbone``).
    """
    if _overridden(cfg):
        return None
    init = _get(cfg, f'model.{backbone_key}.init_cfg')
    if isinstance(init, dict) and init.get('type') == 'Pretrained' and init.get('checkpoint'):
        return None
    return (f'this config trains the paper-setting model.{backbone_key} from RANDOM weights '
            f'(model.{backbone_key}.init_cfg is {init!r}). The paper starts from pretrained '
            f'weights: set model.{backbone_key}.init_cfg=dict(type=\'Pretrained\', '
            f'checkpoint=PATH) to a LOCAL checkpoint ({_option_text(backbone_key)}), or '
            'load_from=PATH; to train from random weights on purpose, add --cfg-options '
            'allow_random_init=True')


def missing_checkpoint(cfg: Any, backbone_key: str) -> Optional[str]:
    """The local checkpoint file that ``model.<backbone_key>.init_cfg`` names and that does
    not exist, or None (no Pretrained init, a ``scheme://`` path, or the file is there)."""
    init = _get(cfg, f'model.{backbone_key}.init_cfg')
    if not (isinstance(init, dict) and init.get('type') == 'Pretrained'):
        return None
    path = init.get('checkpoint')
    if not isinstance(path, str) or '://' in path or osp.isfile(path):
        return None
    return path


def _missing_problem(backbone_key: str, path: str) -> str:
    what = _WHAT.get(backbone_key, ('the pretrained weights', None))[0]
    return (f'model.{backbone_key}.init_cfg.checkpoint is {path!r}, and there is no such file '
            f'(nothing is downloaded). Put {what} at {path!r}, point the config at a LOCAL '
            f'copy ({_option_text(backbone_key)}), or train model.{backbone_key} from random '
            'weights on purpose with --cfg-options allow_random_init=True')


def _random_init_cfg(module: Any) -> Any:
    """The init_cfg ``module`` would have had when built with ``init_cfg=None``."""
    from mmdet.models.backbones import ResNet
    if isinstance(module, ResNet):
        return [dict(type='Kaiming', layer='Conv2d'),
                dict(type='Constant', val=1, layer=['_BatchNorm', 'GroupNorm'])]
    return None


def _submodule(model: Any, dotted: str) -> Any:
    if is_model_wrapper(model):
        model = model.module
    for part in dotted.split('.'):
        model = getattr(model, part, None)
        if model is None:
            return None
    return model


@HOOKS.register_module()
class RequirePretrainedHook(Hook):
    """Stop a training run that would start from random backbone weights (see the
    module docstring).

    Args:
        backbone_key (str): Dotted path of the image backbone under ``model``; the depth
            branch's ResNet is checked as well where the model has one.
    """
    priority = 'VERY_HIGH'

    def __init__(self, backbone_key: str = 'backbone') -> None:
        self.backbone_key = backbone_key
        self._checked = False

    def _check(self, runner) -> None:
        cfg = runner.cfg
        problems, random_parts = [], []
        for key in checked_backbones(cfg, self.backbone_key):
            problem = pretrained_problem(cfg, key)
            if problem is not None:
                problems.append(problem)
                continue
            path = missing_checkpoint(cfg, key)
            init = _get(cfg, f'model.{key}.init_cfg')
            if path is None and isinstance(init, dict) and init.get('type') == 'Pretrained':
                continue                                  # pretrained from a file that exists
            if path is not None and not _overridden(cfg):
                problems.append(_missing_problem(key, path))
                continue
            if path is not None:
                module = _submodule(getattr(runner, 'model', None), key)
                if module is not None:                     # mmengine would fail to load it
                    module.init_cfg = _random_init_cfg(module)
            random_parts.append(f'model.{key}' + (f' (no file at {path!r})' if path else ''))
        if problems:
            raise RuntimeError('RequirePretrainedHook: ' + '\nRequirePretrainedHook: '.join(
                problems))
        if random_parts and not self._checked:
            if cfg.get('load_from') or cfg.get('resume'):
                print_log('RequirePretrainedHook: the weights come from load_from / resume '
                          f'(initialised at random first: {", ".join(random_parts)})',
                          logger='current')
            else:
                print_log('RequirePretrainedHook: allow_random_init=True; these start from '
                          f'RANDOM weights: {", ".join(random_parts)}', logger='current',
                          level=logging.WARNING)
        self._checked = True

    def before_run(self, runner) -> None:
        self._check(runner)

    def before_train(self, runner) -> None:
        if not self._checked:
            self._check(runner)
