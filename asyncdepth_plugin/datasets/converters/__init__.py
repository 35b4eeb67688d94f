from .create import (
                     ITHACA_CAMERAS,
                     ITHACA_CLASSES,
                     LYFT_CAMERAS,
                     LYFT_CLASSES,
                     create_ithaca365,
                     create_lyft,
)
from .frames import frame_info, global_boxes_of, sensor_poses

__all__ = ['create_lyft', 'create_ithaca365', 'frame_info', 'global_boxes_of', 'sensor_poses',
           'LYFT_CLASSES', 'ITHACA_CLASSES', 'LYFT_CAMERAS', 'ITHACA_CAMERAS']
