"""Det3DDataPreprocessor that batches the depth maps, padded exactly like the images.

Shape legend: B batch, T traversals, H x W a sample's image size, Hp x Wp the padded
batch size.
"""
from typing import Optional, Sequence, Tuple

import torch
import torch.nn.functional as F
from mmdet3d.models.data_preprocessors import Det3DDataPreprocessor
from mmdet3d.registry import MODELS

from ..ops import EMPTY_DEPTH

__all__ = ['AsyncDepthDataPreprocessor', 'DEPTH_MAP_KEYS', 'pad_depth_maps']

# the depth maps a batch may carry: the past traversals' and the training target
DEPTH_MAP_KEYS = ('past_depth', 'depth_target')


@MODELS.register_module()
class AsyncDepthDataPreprocessor(Det3DDataPreprocessor):
    """Images as in Det3DDataPreprocessor; ``past_depth`` (T, H, W) per sample padded on the
    right and bottom to the batch's padded image size with -1 (empty) and stacked to
    (B, T, Hp, Wp), ``depth_target`` (H, W) likewise to (B, Hp, Wp); ``past_mask`` stacked
    to (B, T) bool. Depth maps are neither normalised nor colour-converted. Arguments: as
    Det3DDataPreprocessor."""

    def simple_process(self, data: dict, training: bool = False) -> dict:
        data = dict(data, inputs=dict(data['inputs']))      # never edit the caller's batch
        extra = {k: data['inputs'].pop(k) for k in DEPTH_MAP_KEYS + ('past_mask', )
                 if k in data['inputs']}
        out = super().simple_process(data, training)
        if not extra:
            return out
        imgs = out['inputs'].get('imgs')
        if imgs is None:
            raise ValueError(f'{sorted(extra)} need images in the batch (their padding '
                             'follows them)')
        for key in DEPTH_MAP_KEYS:
            if key in extra:
                out['inputs'][key] = pad_depth_maps(extra[key], imgs.shape[-2:], imgs.device)
        if 'past_mask' in extra:
            out['inputs']['past_mask'] = torch.stack(
                [torch.as_tensor(m, dtype=torch.bool) for m in extra['past_mask']]).to(
                    imgs.device)
        return out


def pad_depth_maps(maps: Sequence[torch.Tensor], padded_hw: Tuple[int, int],
                   device: Optional[torch.device]) -> torch.Tensor:
    """Per-sample depth maps (..., H, W) padded on the right and bottom to ``padded_hw``
    with -1 (empty) and stacked to (B, ..., Hp, Wp)."""
    hp, wp = padded_hw
    out = []
    for d in maps:
        d = torch.as_tensor(d).to(device=device, dtype=torch.float32)
        h, w = d.shape[-2:]
        if h > hp or w > wp:
            raise ValueError(f'depth maps {tuple(d.shape)} larger than the padded images '
                             f'{(hp, wp)}: render them after the last image transform')
        out.append(F.pad(d, (0, wp - w, 0, hp - h), value=EMPTY_DEPTH))
    return torch.stack(out)
