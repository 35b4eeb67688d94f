"""SynthTown: a synthetic multi-traversal driving world written in the Lyft and Ithaca365
formats (see docs/synthtown.md)."""
from .generate import dataset_root, generate_dataset
from .presets import PRESETS, Preset, get_preset
from .world import SynthTown

__all__ = ['SynthTown', 'generate_dataset', 'dataset_root', 'Preset', 'PRESETS', 'get_preset']
