from .bev_pool import bev_cell_index, bev_pool, bev_pool_reference
from .render_depth import CHUNK, EMPTY_DEPTH, REDUCTIONS, nearest_depth_per_cell, render_depth

__all__ = ['render_depth', 'nearest_depth_per_cell', 'EMPTY_DEPTH', 'CHUNK', 'REDUCTIONS',
           'bev_pool', 'bev_pool_reference', 'bev_cell_index']
