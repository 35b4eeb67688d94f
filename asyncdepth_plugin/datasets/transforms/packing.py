"""Packing the depth maps and their mask into the model inputs."""
import inspect
from typing import Sequence

from mmdet3d.datasets.transforms import Pack3DDetInputs
from mmdet3d.registry import TRANSFORMS

__all__ = ['PackAsyncDepthInputs']


@TRANSFORMS.register_module()
class PackAsyncDepthInputs(Pack3DDetInputs):
    """``Pack3DDetInputs`` that also packs the past depth maps ``past_depth`` (T, H, W) and
    their mask ``past_mask`` (T,) wherever a pipeline rendered them (AsyncDepthRenderer;
    a baseline pipeline has none, and packs what the stock transform packs), accepts the
    training target ``depth_target`` (H, W) when listed in ``keys``, and packs the frame
    ``token`` with the stock meta keys (``AsyncDepthDetMetric`` matches predictions to
    ground truth by it) and the augmentation records ``img_aug_matrix`` /
    ``lidar_aug_matrix`` (Lift-Splat's geometry); everything else is the stock behaviour.

    Args:
        keys (Sequence[str]): The keys to pack; ``past_depth`` and ``past_mask`` are
            added when absent (packed only where present in the results).
        meta_keys (Sequence[str]): The meta keys. Defaults to the stock ones plus
            ``token``, ``img_aug_matrix`` and ``lidar_aug_matrix``.
    """
    PAST_KEYS = ('past_depth', 'past_mask')
    INPUTS_KEYS = Pack3DDetInputs.INPUTS_KEYS + ['past_depth', 'past_mask', 'depth_target']
    META_KEYS = tuple(inspect.signature(Pack3DDetInputs).parameters['meta_keys'].default) + (
        'token', 'img_aug_matrix', 'lidar_aug_matrix')

    def __init__(self, keys: Sequence[str], meta_keys: Sequence[str] = META_KEYS) -> None:
        keys = tuple(keys)
        super().__init__(keys + tuple(k for k in self.PAST_KEYS if k not in keys),
                         tuple(meta_keys))
