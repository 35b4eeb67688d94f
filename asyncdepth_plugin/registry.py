"""The plugin's registries: one child of each mmdet3d registry, in scope 'asyncdepth_plugin'.

Components are registered in mmdet3d's registries, so configs in the mmdet3d scope (ours
and users') find them. These children are empty; they exist because mmengine tags every
type dict of a base config inherited as ``asyncdepth_plugin::path`` with
``_scope_='asyncdepth_plugin'`` and builds it in the registry of that scope (it imports
``<scope>.registry`` to find it). A child looks a name up in its parents: everything of
mmdet3d and mmengine stays reachable, as in the mmdet3d scope.
"""
from mmdet3d import registry as _mmdet3d
from mmengine.registry import Registry

SCOPE = 'asyncdepth_plugin'
_NAMES = ('RUNNERS', 'RUNNER_CONSTRUCTORS', 'LOOPS', 'HOOKS', 'DATASETS', 'DATA_SAMPLERS',
          'TRANSFORMS', 'MODELS', 'MODEL_WRAPPERS', 'WEIGHT_INITIALIZERS', 'OPTIMIZERS',
          'OPTIM_WRAPPERS', 'OPTIM_WRAPPER_CONSTRUCTORS', 'PARAM_SCHEDULERS', 'METRICS',
          'EVALUATOR', 'TASK_UTILS', 'VISUALIZERS', 'VISBACKENDS', 'LOG_PROCESSORS',
          'INFERENCERS')

__all__ = ['SCOPE'] + list(_NAMES)


def _child(name: str) -> Registry:
    parent = getattr(_mmdet3d, name)
    # locations: what mmengine imports before the first lookup (every component)
    return Registry(parent.name, parent=parent, scope=SCOPE, locations=[SCOPE])


RUNNERS = _child('RUNNERS')
RUNNER_CONSTRUCTORS = _child('RUNNER_CONSTRUCTORS')
LOOPS = _child('LOOPS')
HOOKS = _child('HOOKS')
DATASETS = _child('DATASETS')
DATA_SAMPLERS = _child('DATA_SAMPLERS')
TRANSFORMS = _child('TRANSFORMS')
MODELS = _child('MODELS')
MODEL_WRAPPERS = _child('MODEL_WRAPPERS')
WEIGHT_INITIALIZERS = _child('WEIGHT_INITIALIZERS')
OPTIMIZERS = _child('OPTIMIZERS')
OPTIM_WRAPPERS = _child('OPTIM_WRAPPERS')
OPTIM_WRAPPER_CONSTRUCTORS = _child('OPTIM_WRAPPER_CONSTRUCTORS')
PARAM_SCHEDULERS = _child('PARAM_SCHEDULERS')
METRICS = _child('METRICS')
EVALUATOR = _child('EVALUATOR')
TASK_UTILS = _child('TASK_UTILS')
VISUALIZERS = _child('VISUALIZERS')
VISBACKENDS = _child('VISBACKENDS')
LOG_PROCESSORS = _child('LOG_PROCESSORS')
INFERENCERS = _child('INFERENCERS')
