from .render_depth import EMPTY_DEPTH, render_depth

__all__ = ['render_depth', 'EMPTY_DEPTH']
