"""Packing the depth maps and their mask into the model inputs."""
from mmdet3d.datasets.transforms import Pack3DDetInputs
from mmdet3d.registry import TRANSFORMS

__all__ = ['PackAsyncDepthInputs']


@TRANSFORMS.register_module()
class PackAsyncDepthInputs(Pack3DDetInputs):
    """``Pack3DDetInputs`` that also accepts ``past_depth`` (T, H, W) and ``past_mask`` (T,)
    as model inputs (list them in ``keys``); everything else is the stock behaviour."""
    INPUTS_KEYS = Pack3DDetInputs.INPUTS_KEYS + ['past_depth', 'past_mask']
