"""Giving any mmdet3d image detector the AsyncDepth branch, by a mixin.

``AsyncDepthMixin.extract_feat`` runs the detector's own feature extractor, the depth
featurizer on ``past_depth`` / ``past_mask``, and the fusion; the head and losses are the
detector's, unchanged. A new detector is one line: ``class X(AsyncDepthMixin, Base)``.
Without writing any class, ``dict(type='AsyncDepthDetector', base='SMOKEMono3D', ...)``
composes the mixin with any registered detector by config.
"""
from mmdet3d.models.detectors import FCOSMono3D
from mmdet3d.registry import MODELS
from mmengine.logging import print_log

from .lss_detector import LSSDetector

__all__ = ['AsyncDepthMixin', 'AsyncDepthFCOSMono3D', 'AsyncDepthLSSDetector',
           'asyncdepth_detector', 'compose', 'register_mixin', 'registered_detector']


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

    def __init__(self, depth_featurizer: dict, fusion: dict, **kwargs):
        featurizer, fuser = MODELS.build(depth_featurizer), MODELS.build(fusion)
        # a base detector names (the config whose in_channels takes the fused width, the
        # config whose out_channels is the image width) in ``fused_input``; LSSDetector:
        # ('view_transform', 'img_neck')
        keys = getattr(self, 'fused_input', ('bbox_head', 'neck'))
        kwargs = _widen_head(kwargs, featurizer, fuser, *keys)
        super().__init__(**kwargs)
        self.depth_featurizer = featurizer
        self.fusion = fuser

    def extract_feat(self, batch_inputs_dict):
        img_feats = super().extract_feat(batch_inputs_dict)
        if 'past_depth' not in batch_inputs_dict:
            raise KeyError('AsyncDepth detectors need past_depth / past_mask inputs: add '
                           'LoadPastTraversals, AsyncDepthRenderer and PackAsyncDepthInputs '
                           '(keys past_depth, past_mask) to the pipeline')
        depth_feats = self.depth_featurizer(batch_inputs_dict['past_depth'],
                                            batch_inputs_dict['past_mask'])
        return self.fusion(tuple(img_feats), depth_feats)


def _widen_head(kwargs, featurizer, fusion, head_key='bbox_head', neck_key='neck'):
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
class AsyncDepthFCOSMono3D(AsyncDepthMixin, FCOSMono3D):
    """FCOS3D + AsyncDepth."""


@MODELS.register_module()
class AsyncDepthLSSDetector(AsyncDepthMixin, LSSDetector):
    """Lift-Splat + AsyncDepth: the depth features join the image features before the
    depth net (the authors' placement; fusion ``depth_levels=[0]``: the stride-8 level)."""


@MODELS.register_module(name='AsyncDepthDetector')
def asyncdepth_detector(base, depth_featurizer, fusion, **kwargs):
    """Build ``base`` (a registered detector name) with the AsyncDepth branch.

    Args:
        base (str): Registered detector type, e.g. 'SMOKEMono3D' or 'FCOSMono3D'.
        depth_featurizer (dict): Depth featurizer config.
        fusion (dict): Fusion config.
        **kwargs: The base detector's arguments.

    Returns:
        nn.Module: an instance of ``AsyncDepth<Base>`` (AsyncDepthMixin + the base class).
    """
    cls = compose(AsyncDepthMixin, 'AsyncDepth', registered_detector(base, 'AsyncDepthDetector'))
    return cls(depth_featurizer=depth_featurizer, fusion=fusion, **kwargs)


def registered_detector(base: str, who: str) -> type:
    """The registered detector class named ``base`` (a clear error otherwise)."""
    cls = MODELS.get(base)
    if cls is None or not isinstance(cls, type):
        raise KeyError(f'{who}: base {base!r} is not a registered detector')
    return cls


_COMPOSED = {}
# the mixins that compose by name prefix: ``<prefix><Base>`` is (mixin, Base)
_PREFIXES = {}


def register_mixin(prefix: str, mixin: type) -> None:
    """Let ``<prefix><Base>`` name the composition of ``mixin`` with ``Base`` (pickle)."""
    _PREFIXES[prefix] = mixin


def compose(mixin: type, prefix: str, cls: type) -> type:
    """The class ``<prefix><Base>`` (``mixin`` + ``cls``), made once per pair."""
    register_mixin(prefix, mixin)
    if (mixin, cls) not in _COMPOSED:
        name = f'{prefix}{cls.__name__}'
        _COMPOSED[(mixin, cls)] = type(name, (mixin, cls),
                                       {'__module__': __name__, '__qualname__': name})
    return _COMPOSED[(mixin, cls)]


register_mixin('AsyncDepth', AsyncDepthMixin)


def __getattr__(name):
    """Composed classes by name (PEP 562), so that pickle, which stores a class as
    ``module.name``, finds ``AsyncDepthSMOKEMono3D`` even in a fresh process."""
    for prefix, mixin in list(_PREFIXES.items()):
        if name.startswith(prefix) and len(name) > len(prefix):
            rest = name[len(prefix):]
            cls = MODELS.get(rest)
            if not isinstance(cls, type) and rest.startswith(tuple(_PREFIXES)):
                cls = __getattr__(rest)         # nested compositions
            if isinstance(cls, type):
                return compose(mixin, prefix, cls)
    raise AttributeError(f'module {__name__!r} has no attribute {name!r}')
