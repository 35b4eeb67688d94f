from .compact_featurizer import CompactDepthFeaturizer, traversal_statistics
from .data_preprocessor import AsyncDepthDataPreprocessor
from .depth_featurizer import DepthFeaturizer, DownsampleAverage, encode_depth, pool_traversals
from .depth_supervision import (
                        DenseDepthHead,
                        DepthSupervisionMixin,
                        depth_supervised_detector,
)
from .detectors import (
                        AsyncDepthFCOSMono3D,
                        AsyncDepthLSSDetector,
                        AsyncDepthMixin,
                        asyncdepth_detector,
)
from .fusion import FusionConcat
from .lss_detector import LSSDetector, batch_lidar2img
from .view_transform import LSSViewTransform

__all__ = ['DepthFeaturizer', 'DownsampleAverage', 'FusionConcat', 'pool_traversals',
           'encode_depth', 'CompactDepthFeaturizer', 'traversal_statistics',
           'AsyncDepthDataPreprocessor', 'AsyncDepthMixin', 'AsyncDepthFCOSMono3D',
           'asyncdepth_detector', 'LSSDetector', 'AsyncDepthLSSDetector', 'LSSViewTransform',
           'batch_lidar2img', 'DenseDepthHead', 'DepthSupervisionMixin',
           'depth_supervised_detector']
