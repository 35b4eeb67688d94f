from .bev_decoder import ResidualBEVEncoder, UpsampleBEVNeck
from .center_head import ClassNMSCenterHead, task_nms_rules
from .compact_featurizer import CompactDepthFeaturizer, traversal_statistics
from .data_preprocessor import AsyncDepthDataPreprocessor
from .depth_featurizer import DepthFeaturizer, DownsampleAverage, encode_depth, pool_traversals
from .depth_supervision import (
                        DenseDepthHead,
                        DepthSupervisedFCOSMono3D,
                        DepthSupervisedSMOKEMono3D,
                        DepthSupervisionMixin,
)
from .detectors import (
                        AsyncDepthFCOSMono3D,
                        AsyncDepthLSSDetector,
                        AsyncDepthMixin,
                        AsyncDepthSMOKEMono3D,
)
from .fusion import FusionConcat
from .lss_detector import LSSDetector, batch_lidar2img
from .view_transform import LSSViewTransform

__all__ = ['DepthFeaturizer', 'DownsampleAverage', 'FusionConcat', 'pool_traversals',
           'encode_depth', 'CompactDepthFeaturizer', 'traversal_statistics',
           'AsyncDepthDataPreprocessor', 'AsyncDepthMixin', 'AsyncDepthFCOSMono3D',
           'AsyncDepthSMOKEMono3D', 'LSSDetector', 'AsyncDepthLSSDetector', 'LSSViewTransform',
           'batch_lidar2img', 'ResidualBEVEncoder', 'UpsampleBEVNeck', 'DenseDepthHead',
           'DepthSupervisionMixin',
           'DepthSupervisedFCOSMono3D', 'DepthSupervisedSMOKEMono3D', 'ClassNMSCenterHead',
           'task_nms_rules']
