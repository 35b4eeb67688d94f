from .depth_featurizer import DepthFeaturizer, DownsampleAverage, pool_traversals
from .fusion import FusionConcat

__all__ = ['DepthFeaturizer', 'DownsampleAverage', 'FusionConcat', 'pool_traversals']
