"""Refuse to train a paper-setting config from random weights unless the config says so.

The paper's detectors start from pretrained image backbones (Swin-T on nuImages for
Lift-Splat, ResNet-101 caffe for FCOS3D). mmengine builds an ``init_cfg=None`` backbone
silently from random weights, and a run of 20 epochs would then measure another model.
:class:`RequirePretrainedHook` (in the paper configs' ``custom_hooks``) stops the run before
the first iteration unless one of these holds:

- the backbone's ``init_cfg`` is ``dict(type='Pretrained', checkpoint=PATH)``;
- ``load_from`` is set (e.g. FCOS3D stage 2 from stage 1) or ``resume`` is True;
- the config sets ``allow_random_init = True`` (the command-line form:
  ``--cfg-options allow_random_init=True``).

It reads the run's config (``runner.cfg``), so it works with mmengine's stock ``Runner``
and the plugin's tools alike.
"""
from typing import Any, Optional

from mmdet3d.registry import HOOKS
from mmengine.hooks import Hook

__all__ = ['RequirePretrainedHook', 'pretrained_problem']


def _get(cfg: Any, dotted: str) -> Any:
    node = cfg
    for part in dotted.split('.'):
        if node is None or not hasattr(node, 'get'):
            return None
        node = node.get(part)
    return node


def pretrained_problem(cfg: Any, backbone_key: str) -> Optional[str]:
    """Why ``cfg`` would train ``model.<backbone_key>`` from random weights, or None.

    Args:
        cfg (Config | dict): The run's config.
        backbone_key (str): Dotted path of the backbone under ``model`` (``img_backbone``
            for Lift-Splat, ``backbone`` for FCOS3D).
    """
    if cfg.get('allow_random_init', False) or cfg.get('load_from') or cfg.get('resume'):
        return None
    init = _get(cfg, f'model.{backbone_key}.init_cfg')
    if isinstance(init, dict) and init.get('type') == 'Pretrained' and init.get('checkpoint'):
        return None
    return (f'this config trains the paper-setting model.{backbone_key} from RANDOM weights '
            f'(model.{backbone_key}.init_cfg is {init!r}). The paper starts from pretrained '
            f'weights: set model.{backbone_key}.init_cfg=dict(type=\'Pretrained\', '
            'checkpoint=PATH) to a LOCAL checkpoint (--cfg-options '
            f'model.{backbone_key}.init_cfg.type=Pretrained '
            f'model.{backbone_key}.init_cfg.checkpoint=PATH), or load_from=PATH; to train '
            'from random weights on purpose, add --cfg-options allow_random_init=True')


@HOOKS.register_module()
class RequirePretrainedHook(Hook):
    """Stop a training run that would start from random backbone weights (see the
    module docstring).

    Args:
        backbone_key (str): Dotted path of the checked backbone under ``model``.
    """
    priority = 'VERY_HIGH'

    def __init__(self, backbone_key: str = 'backbone') -> None:
        self.backbone_key = backbone_key

    def before_train(self, runner) -> None:
        problem = pretrained_problem(runner.cfg, self.backbone_key)
        if problem is not None:
            raise RuntimeError(f'RequirePretrainedHook: {problem}')
