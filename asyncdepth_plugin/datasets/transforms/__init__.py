from .past_traversals import LoadPastTraversals, PastTraversalNoise

__all__ = ['LoadPastTraversals', 'PastTraversalNoise']
