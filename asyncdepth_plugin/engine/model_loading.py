"""Building a model from its config and loading a checkpoint into it, for inference."""
import copy
import os.path as osp
from typing import Optional

import torch
from mmdet3d.registry import MODELS
from mmengine.config import Config
from mmengine.registry import init_default_scope
from mmengine.runner import load_checkpoint

__all__ = ['load_model', 'default_device']


def default_device() -> str:
    """'cuda' when a GPU is visible, else 'cpu'."""
    return 'cuda' if torch.cuda.is_available() else 'cpu'


def load_model(cfg: Config, checkpoint: str, device: Optional[str] = None) -> torch.nn.Module:
    """Build ``cfg.model`` and load ``checkpoint`` (strictly) into it, in eval mode.

    Raises:
        FileNotFoundError: naming the checkpoint.
    """
    if not osp.isfile(checkpoint):
        raise FileNotFoundError(f'checkpoint {checkpoint!r} not found')
    init_default_scope(cfg.get('default_scope', 'mmdet3d'))
    model = MODELS.build(copy.deepcopy(cfg.model))
    load_checkpoint(model, checkpoint, map_location='cpu', strict=True, logger='current')
    return model.to(device or default_device()).eval()
