"""The study's pictures of a trained baseline / AsyncDepth pair: Figure 1 and Figure S1."""
from typing import List, Optional, Sequence

from mmengine.config import Config

from asyncdepth_plugin.engine import load_model
from asyncdepth_plugin.visualization import draw_sample_figures

__all__ = ['study_figures']


def study_figures(base_cfg: Config, ad_cfg: Config, base_ckpt: str, ad_ckpt: str,
                  out_dir: str, num: int = 3,
                  indices: Optional[Sequence[int]] = None) -> List[str]:
    """Figure 1 and Figure S1 for ``num`` test samples of a baseline / AsyncDepth pair.

    Returns:
        list[str]: The written PNGs.
    """
    models = dict(baseline=(base_cfg, load_model(base_cfg, base_ckpt)),
                  AsyncDepth=(ad_cfg, load_model(ad_cfg, ad_ckpt)))
    return draw_sample_figures(ad_cfg, models, out_dir, indices=indices, num=num)
