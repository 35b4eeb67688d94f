from .index import TraversalFrame, build_traversal_index

__all__ = ['TraversalFrame', 'build_traversal_index']
