from .atomic_io import atomic_write, dump_atomic

__all__ = ['atomic_write', 'dump_atomic']
