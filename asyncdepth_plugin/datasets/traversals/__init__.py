from .index import (
                    HISTORIES,
                    DriveTable,
                    TraversalFrame,
                    build_traversal_index,
                    drive_traversal,
                    later_than_sample,
                    rank_traversals,
)

__all__ = ['TraversalFrame', 'DriveTable', 'HISTORIES', 'build_traversal_index',
           'drive_traversal', 'rank_traversals', 'later_than_sample']
