"""Which names this package has put into the OpenMMLab registries."""
from typing import Dict, List

from mmengine.registry import MODEL_WRAPPERS, RUNNERS

__all__ = ['registered_components']


def _registries():
    from mmdet3d import registry as r
    return {'MODELS': r.MODELS, 'TRANSFORMS': r.TRANSFORMS, 'DATASETS': r.DATASETS,
            'METRICS': r.METRICS, 'TASK_UTILS': r.TASK_UTILS, 'HOOKS': r.HOOKS,
            'RUNNERS': RUNNERS,
            'MODEL_WRAPPERS': MODEL_WRAPPERS}


def registered_components() -> Dict[str, List[str]]:
    """List the components registered by :mod:`asyncdepth_plugin`.

    Returns:
        dict[str, list[str]]: registry name -> sorted registered names, only for
        registries that hold at least one of this package's classes.
    """
    out = {}
    for reg_name, registry in _registries().items():
        names = sorted(name for name, obj in registry.module_dict.items()
                       if getattr(obj, '__module__', '').startswith('asyncdepth_plugin.'))
        if names:
            out[reg_name] = names
    return out
