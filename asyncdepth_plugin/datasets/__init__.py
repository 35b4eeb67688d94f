from .ithaca365_tables import Ithaca365Tables
from .lidar_io import load_lidar_bin
from .past_traversal_dataset import Ithaca365Dataset, LyftResplitDataset, PastTraversalDataset
from .random_mono3d import RandomMono3DDataset
from .transforms import LoadPastTraversals, PastTraversalNoise

__all__ = ['Ithaca365Tables', 'RandomMono3DDataset', 'LyftResplitDataset', 'Ithaca365Dataset',
           'PastTraversalDataset', 'load_lidar_bin', 'LoadPastTraversals',
           'PastTraversalNoise']
