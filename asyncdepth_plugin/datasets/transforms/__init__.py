from ...structures import image_aug_matrix
from .image_aug import RandomImageAug3D
from .packing import PackAsyncDepthInputs
from .past_traversals import LoadPastTraversals, MapPastTraversals, PastTraversalNoise
from .render_depth_maps import AsyncDepthRenderer, RenderDepthTarget
from .scene_aug import RandomSceneAug3D

__all__ = ['LoadPastTraversals', 'MapPastTraversals', 'PastTraversalNoise', 'AsyncDepthRenderer',
           'RenderDepthTarget',
           'image_aug_matrix', 'PackAsyncDepthInputs', 'RandomImageAug3D', 'RandomSceneAug3D']
