"""AsyncDepth for MMDetection3D: monocular 3D detectors with LiDAR from the past.

Importing this package registers every component in the mmdet3d registries (configs do it
with ``custom_imports = dict(imports=['asyncdepth_plugin'])``) and applies the
compatibility shims of :mod:`asyncdepth_plugin.compat`. The inferencer registers in
mmdet3d's ``INFERENCERS`` when :mod:`asyncdepth_plugin.apis` is imported (as mmdet3d's own
inferencers with ``mmdet3d.apis``).
"""
from . import engine  # noqa: F401  (registers RUNNERS, LOOPS, DATA_SAMPLERS)
from . import compat
from . import datasets  # noqa: F401  (registers DATASETS, TRANSFORMS)
from . import evaluation  # noqa: F401  (registers METRICS)
from . import models  # noqa: F401  (registers MODELS)
from . import visualization  # noqa: F401  (registers VISUALIZERS, its HOOKS)
from . import registry  # noqa: F401  (the asyncdepth_plugin scope, for package:: configs)
from .registry_utils import registered_components
from .version import __version__

compat.apply_all()

__all__ = ['__version__', 'registered_components']
