"""Det3DDataPreprocessor that batches the depth maps, padded exactly like the images.

Shape legend: B batch, T traversals, H x W a sample's image size, Hp x Wp the padded
batch size.
"""
import torch
import torch.nn.functional as F
from mmdet3d.models.data_preprocessors import Det3DDataPreprocessor
from mmdet3d.registry import MODELS

from ..ops import EMPTY_DEPTH

__all__ = ['AsyncDepthDataPreprocessor']


@MODELS.register_module()
class AsyncDepthDataPreprocessor(Det3DDataPreprocessor):
    """Images as in Det3DDataPreprocessor; ``past_depth`` (T, H, W) per sample padded on the
    right and bottom to the batch's padded image size with -1 (empty) and stacked to
    (B, T, Hp, Wp); ``past_mask`` stacked to (B, T) bool. Depth maps are neither
    normalised nor colour-converted. Arguments: as Det3DDataPreprocessor."""

    def simple_process(self, data, training=False):
        data = dict(data, inputs=dict(data['inputs']))      # never edit the caller's batch
        extra = {k: data['inputs'].pop(k) for k in ('past_depth', 'past_mask')
                 if k in data['inputs']}
        out = super().simple_process(data, training)
        if not extra:
            return out
        imgs = out['inputs'].get('imgs')
        if imgs is None:
            raise ValueError('past_depth needs images in the batch (its padding follows them)')
        hp, wp = imgs.shape[-2:]
        depths = []
        for d in extra['past_depth']:
            d = torch.as_tensor(d).to(device=imgs.device, dtype=torch.float32)
            h, w = d.shape[-2:]
            if h > hp or w > wp:
                raise ValueError(f'depth maps {tuple(d.shape)} larger than the padded images '
                                 f'{(hp, wp)}: render them after the last image transform')
            depths.append(F.pad(d, (0, wp - w, 0, hp - h), value=EMPTY_DEPTH))
        out['inputs']['past_depth'] = torch.stack(depths)
        out['inputs']['past_mask'] = torch.stack(
            [torch.as_tensor(m, dtype=torch.bool) for m in extra['past_mask']]).to(imgs.device)
        return out
