from .bev_pool import bev_cell_index, bev_pool, bev_pool_reference, sort_cumsum_pool
from .box_nms import circle_nms, scaled_rotate_nms
from .render_depth import (
    CHUNK,
    EMPTY_DEPTH,
    REDUCTIONS,
    nearest_depth_per_cell,
    numpy_zbuffer,
    render_depth,
)

__all__ = ['render_depth', 'nearest_depth_per_cell', 'EMPTY_DEPTH', 'CHUNK', 'REDUCTIONS',
           'bev_pool', 'bev_pool_reference', 'bev_cell_index', 'numpy_zbuffer',
           'sort_cumsum_pool', 'circle_nms', 'scaled_rotate_nms']
