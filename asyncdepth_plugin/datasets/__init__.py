from .ithaca365_tables import Ithaca365Tables
from .random_mono3d import RandomMono3DDataset

__all__ = ['Ithaca365Tables', 'RandomMono3DDataset']
