from .build_map import build_lyft_map, lyft_drives
from .index import (
    HISTORIES,
    DriveTable,
    TraversalFrame,
    build_traversal_index,
    drive_traversal,
    later_than_sample,
    rank_traversals,
)
from .map import MapAnswer, MapDrive, MapError, TraversalMap

__all__ = ['TraversalFrame', 'DriveTable', 'HISTORIES', 'build_traversal_index',
           'drive_traversal', 'rank_traversals', 'later_than_sample', 'TraversalMap',
           'MapDrive', 'MapAnswer', 'MapError', 'build_lyft_map', 'lyft_drives']
