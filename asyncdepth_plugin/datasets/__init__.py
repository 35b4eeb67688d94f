from .random_mono3d import RandomMono3DDataset

__all__ = ['RandomMono3DDataset']
