"""Packing the depth maps and their mask into the model inputs."""
import inspect

from mmdet3d.datasets.transforms import Pack3DDetInputs
from mmdet3d.registry import TRANSFORMS

__all__ = ['PackAsyncDepthInputs']


@TRANSFORMS.register_module()
class PackAsyncDepthInputs(Pack3DDetInputs):
    """``Pack3DDetInputs`` that also accepts ``past_depth`` (T, H, W), ``past_mask`` (T,)
    and the training target ``depth_target`` (H, W) as model inputs (list them in
    ``keys``), and packs the frame ``token`` with the stock meta keys
    (``AsyncDepthDetMetric`` matches predictions to ground truth by it) and the
    augmentation records ``img_aug_matrix`` / ``lidar_aug_matrix`` (Lift-Splat's
    geometry); everything else is the stock behaviour."""
    INPUTS_KEYS = Pack3DDetInputs.INPUTS_KEYS + ['past_depth', 'past_mask', 'depth_target']
    META_KEYS = tuple(inspect.signature(Pack3DDetInputs).parameters['meta_keys'].default) + (
        'token', 'img_aug_matrix', 'lidar_aug_matrix')

    def __init__(self, keys: tuple, meta_keys: tuple = META_KEYS) -> None:
        super().__init__(keys, meta_keys)
