"""Giving an mmdet3d image detector the AsyncDepth branch, by a mixin.

``AsyncDepthMixin.extract_feat`` runs the detector's own feature extractor, the depth
featurizer on ``past_depth`` / ``past_mask``, and the fusion; the head and losses are the
detector's, unchanged. Each supported detector is one registered class defined here:
``AsyncDepthFCOSMono3D``, ``AsyncDepthSMOKEMono3D`` and ``AsyncDepthLSSDetector``; another
detector is one line, ``class AsyncDepthX(AsyncDepthMixin, X)``, registered; a detector
that is one of these with another head needs none (mmdet3d's PGD is ``FCOSMono3D`` with
``PGDHead``: ``AsyncDepthFCOSMono3D``).

The single-stage image detectors also take ``depth_supervision`` (None: off), the dense
depth loss of :mod:`.depth_supervision` (beyond the paper).
"""
from typing import Sequence, Tuple

from mmdet3d.models.detectors import FCOSMono3D, SMOKEMono3D
from mmdet3d.registry import MODELS
from mmengine.logging import print_log
from torch import Tensor, nn

from .depth_supervision import DepthSupervisionMixin
from .lss_detector import LSSDetector, drop_unused_fpn_outputs

__all__ = ['AsyncDepthMixin', 'AsyncDepthFCOSMono3D', 'AsyncDepthSMOKEMono3D',
           'AsyncDepthLSSDetector']


class AsyncDepthMixin:
    """Mixin for detectors whose ``extract_feat(batch_inputs_dict)`` returns per-level
    image features.

    The head's width follows the depth branch: when ``bbox_head.in_channels`` is the
    image neck's ``out_channels`` (the unchanged detector's value), it is set to the fused
    width (``fusion.fused_channels(neck, featurizer)``: 256 + 128 = 384 for the learned
    featurizer, 256 + 1 for Down.+Avg.); any other value must equal the fused width. A
    base class may name other configs in ``fused_input = (head_key, neck_key)``:
    LSSDetector widens ``view_transform`` from ``img_neck``.

    Args:
        depth_featurizer (dict): A DepthFeaturizer (or DownsampleAverage) config.
        fusion (dict): A FusionConcat config.
        **kwargs: The detector's own arguments.
    """

    def __init__(self, depth_featurizer: dict, fusion: dict, **kwargs) -> None:
        featurizer, fuser = MODELS.build(depth_featurizer), MODELS.build(fusion)
        # a base detector names (the config whose in_channels takes the fused width, the
        # config whose out_channels is the image width) in ``fused_input``; LSSDetector:
        # ('view_transform', 'img_neck')
        keys = getattr(self, 'fused_input', ('bbox_head', 'neck'))
        kwargs = _widen_head(kwargs, featurizer, fuser, *keys)
        super().__init__(**kwargs)
        self.depth_featurizer = featurizer
        self.fusion = fuser

    def extract_feat(self, batch_inputs_dict: dict) -> Tuple[Tensor, ...]:
        img_feats = super().extract_feat(batch_inputs_dict)
        if 'past_depth' not in batch_inputs_dict:
            raise KeyError('AsyncDepth detectors need past_depth / past_mask inputs: add '
                           'LoadPastTraversals, AsyncDepthRenderer and PackAsyncDepthInputs '
                           '(keys past_depth, past_mask) to the pipeline')
        depth_feats = self.depth_featurizer(batch_inputs_dict['past_depth'],
                                            batch_inputs_dict['past_mask'])
        return self.fusion(tuple(img_feats), depth_feats)


def _widen_head(kwargs: dict, featurizer: nn.Module, fusion: nn.Module,
                head_key: str = 'bbox_head', neck_key: str = 'neck') -> dict:
    """``kwargs`` with ``<head_key>.in_channels`` set to the fused width (see the mixin)."""
    head, neck = kwargs.get(head_key), kwargs.get(neck_key)
    depth_c = getattr(featurizer, 'out_channels', None)
    if not (isinstance(head, dict) and 'in_channels' in head and isinstance(neck, dict)
            and isinstance(neck.get('out_channels'), int) and depth_c):
        return kwargs
    img_c = neck['out_channels']
    fused = fusion.fused_channels(img_c, depth_c)
    if head['in_channels'] == fused:
        return kwargs
    if head['in_channels'] != img_c:
        raise ValueError(f'{head_key}.in_channels is {head["in_channels"]}, but the fused '
                         f'features have {fused} channels (image neck {img_c} + depth '
                         f'branch {depth_c}); leave it at {img_c} to have it set')
    print_log(f'AsyncDepth: {head_key}.in_channels {img_c} -> {fused} (image {img_c} + '
              f'depth {depth_c})', logger='current')
    return dict(kwargs, **{head_key: dict(head, in_channels=fused)})


@MODELS.register_module()
class AsyncDepthFCOSMono3D(DepthSupervisionMixin, AsyncDepthMixin, FCOSMono3D):
    """FCOS3D + AsyncDepth, and PGD + AsyncDepth with ``bbox_head=dict(type='PGDHead')``
    (``depth_supervision``: the optional dense depth loss)."""


@MODELS.register_module()
class AsyncDepthSMOKEMono3D(DepthSupervisionMixin, AsyncDepthMixin, SMOKEMono3D):
    """SMOKE + AsyncDepth: the reuse of the branch on another stock mmdet3d detector
    (``depth_supervision``: the optional dense depth loss)."""


@MODELS.register_module()
class AsyncDepthLSSDetector(AsyncDepthMixin, LSSDetector):
    """Lift-Splat + AsyncDepth: the depth features join the image features before the
    depth net (the authors' placement; fusion ``depth_levels=[0]``: the stride-8 level).
    The depth FPN's levels that are not fused lose their output convs (no gradient, see
    ``drop_unused_fpn_outputs``)."""

    def __init__(self, depth_featurizer: dict, fusion: dict, **kwargs) -> None:
        super().__init__(depth_featurizer=depth_featurizer, fusion=fusion, **kwargs)
        levels = self.fusion.depth_levels
        neck = getattr(self.depth_featurizer, 'neck', None)
        if levels is not None and neck is not None:
            drop_unused_fpn_outputs(neck, levels)


def _removed(old: str, new: Sequence[str]):
    """A registered name of an older version that now only says what replaces it."""

    def build(*args, **kwargs):
        raise KeyError(f'model type {old!r} was removed: use one of the registered classes '
                       f'{", ".join(new)} (with depth_supervision=dict(...) for the dense '
                       'depth loss). Checkpoints of the old composed classes load into them '
                       'unchanged (the state-dict keys are the same)')

    build.__name__ = old
    return build


MODELS.register_module(name='AsyncDepthDetector',
                       module=_removed('AsyncDepthDetector',
                                       ['AsyncDepthFCOSMono3D', 'AsyncDepthSMOKEMono3D',
                                        'AsyncDepthLSSDetector']))
MODELS.register_module(name='DepthSupervisedDetector',
                       module=_removed('DepthSupervisedDetector',
                                       ['DepthSupervisedFCOSMono3D',
                                        'DepthSupervisedSMOKEMono3D',
                                        'AsyncDepthFCOSMono3D', 'AsyncDepthSMOKEMono3D']))
