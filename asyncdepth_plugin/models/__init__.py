from .data_preprocessor import AsyncDepthDataPreprocessor
from .depth_featurizer import DepthFeaturizer, DownsampleAverage, pool_traversals
from .detectors import AsyncDepthFCOSMono3D, AsyncDepthMixin, asyncdepth_detector
from .fusion import FusionConcat

__all__ = ['DepthFeaturizer', 'DownsampleAverage', 'FusionConcat', 'pool_traversals',
           'AsyncDepthDataPreprocessor', 'AsyncDepthMixin', 'AsyncDepthFCOSMono3D',
           'asyncdepth_detector']
