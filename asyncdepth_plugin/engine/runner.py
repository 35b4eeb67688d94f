"""``AsyncDepthRunner``: mmengine's Runner, with the config's knobs applied first.

Plugin configs set ``runner_type = 'AsyncDepthRunner'``; mmengine's and mmdet3d's tools
then build this runner (``RUNNERS.build(cfg)``), whose :meth:`from_cfg` applies
:func:`~asyncdepth_plugin.engine.knobs.apply_knobs` to a copy of the config before the
usual build, so ``--cfg-options`` knobs reach the pipelines and the model, and the config
dumped into the work directory is the one that ran. It is registered in mmengine's root
RUNNERS registry: mmdet3d's tools build the runner before any default scope is set.
"""
import copy

from mmengine.config import Config
from mmengine.registry import RUNNERS
from mmengine.runner import Runner

from .knobs import apply_knobs

__all__ = ['AsyncDepthRunner']


@RUNNERS.register_module()
class AsyncDepthRunner(Runner):
    """mmengine ``Runner`` whose :meth:`from_cfg` applies the AsyncDepth knobs."""

    @classmethod
    def from_cfg(cls, cfg: Config) -> 'AsyncDepthRunner':
        cfg = copy.deepcopy(cfg)
        cfg.pop('runner_type', None)
        return super().from_cfg(apply_knobs(cfg))
