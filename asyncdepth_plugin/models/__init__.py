from .compact_featurizer import CompactDepthFeaturizer, traversal_statistics
from .data_preprocessor import AsyncDepthDataPreprocessor
from .depth_featurizer import DepthFeaturizer, DownsampleAverage, encode_depth, pool_traversals
from .detectors import AsyncDepthFCOSMono3D, AsyncDepthMixin, asyncdepth_detector
from .fusion import FusionConcat

__all__ = ['DepthFeaturizer', 'DownsampleAverage', 'FusionConcat', 'pool_traversals',
           'encode_depth', 'CompactDepthFeaturizer', 'traversal_statistics',
           'AsyncDepthDataPreprocessor', 'AsyncDepthMixin', 'AsyncDepthFCOSMono3D',
           'asyncdepth_detector']
