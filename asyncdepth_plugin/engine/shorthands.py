"""Command-line shorthands: one short name per ablation, expanded to full config paths.

A config on disk is the run: nothing rewrites it between loading and building, and the
plugin's configs build with mmengine's stock ``Runner``. mmengine resolves a config's
variables when it parses the file, so one setting (the number of past traversals, say)
lives at several paths of the parsed config (each ``LoadPastTraversals`` step). A
shorthand such as ``--cfg-options num_traversals=2`` names the setting once;
:func:`expand_shorthands` turns it into the ``--cfg-options`` at full paths that a user
could have written (``train_dataloader.dataset.pipeline.2.num_traversals=2``, ...), and
the tools merge those like any other option. So the dumped config is the same as with
the values written at their full paths (a test checks each shorthand).

The table of shorthands is :data:`SHORTHANDS` (docs/experiments.md lists it). A
command-line key that is neither a key of the config nor a shorthand is refused, with the
closest known name (:func:`~asyncdepth_plugin.engine.option_keys.check_option_keys`).
"""
import copy
import os.path as osp
from typing import Any, Dict, Optional, Tuple

from mmengine.config import Config, ConfigDict

from ..ops import REDUCTIONS
from .config_diff import full_path_options, plain
from .config_walk import TEST_LOADERS, TRAIN_LOADERS, find_transforms, iter_pipelines, leaf_datasets

__all__ = ['SHORTHANDS', 'expand_shorthands', 'apply_shorthands', 'split_shorthands']

SHORTHANDS = {
    'data_root': 'data_root of every dataloader; the evaluators follow their dataset',
    'raw_prefix': 'folder of the raw dataset below data_root (images and LiDAR files)',
    'train_ann_file': 'info file of the training dataset (relative to data_root)',
    'test_ann_file': 'info file of the val / test datasets (relative to data_root)',
    'min_train_lidar_pts': 'training targets with fewer LiDAR points in their keyframe scan '
                           'are dropped (the training datasets\' min_lidar_pts; 0: all, '
                           'mmdet3d\'s rule; 1: those the evaluation counts)',
    'classes': 'the detected and evaluated classes (a subset of the info files\'); the '
               'head\'s num_classes follows',
    'num_traversals': 'past traversals at training (LoadPastTraversals; 0 = none, masked); '
                      'also at test time unless test_num_traversals is set',
    'test_num_traversals': 'past traversals at val / test time (the paper\'s N_max)',
    'traversal_dropout': 'share of the training samples loaded without any traversal, the '
                         'others with a random count from 1 to num_traversals (beyond the '
                         'paper; 0: off, the paper\'s recipe)',
    'depth_pool': "pooling over traversals: 'mean' or 'max'",
    'depth_featurizer_type': "a key of depth_featurizers ('learned', 'downsample_average', "
                             "'compact', 'compact_stride2', 'compact_lite', "
                             "'compact_lite_s2d'); the fusion and head widths follow",
    'depth_channels': "width of the depth branch's levels (its neck's out_channels; None: "
                      "the entry's own: 128 at the authors' settings, 32 in the CPU "
                      "configs); the fusion and head widths follow",
    'depth_featurizer_init': 'None (random) or a LOCAL checkpoint for the depth backbone',
    'past_noise': 'test-time localisation noise: dict(sigma_t=m, sigma_r=deg, seed=int)',
    'train_past_noise': 'training localisation noise (augmentation), same keys',
    'sync_depth': 'True: render the current LiDAR scan instead (the SyncDepth oracle)',
    'past_depth_reduce': "the point a depth map keeps where several share a pixel: "
                         "'farthest' (the paper's) or 'nearest' (beyond the paper)",
    'max_iters': 'training length; schedulers ending at the old length end at the new one',
    'depth_supervision': 'None, or a DenseDepthHead config (e.g. dict(loss_weight=1.0)): '
                         'train with the current LiDAR scan as a dense depth target of the '
                         'features the head sees (beyond the paper; training pipelines '
                         'only, nothing changes at test time)',
}

_EVALUATORS = {'val_dataloader': 'val_evaluator', 'test_dataloader': 'test_evaluator'}


def _require(found: list, knob: str, what: str, which: str) -> list:
    if not found:
        raise KeyError(f'shorthand {knob!r}: the {which} pipelines have no {what}; this '
                       'config has no AsyncDepth branch there')
    return found


def as_share(value: Any, key: str) -> float:
    """``value`` of the command-line key ``key`` as a share in [0, 1).

    Raises:
        ValueError: naming the key when ``value`` is not a number in [0, 1).
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)) or \
            not 0.0 <= float(value) < 1.0:
        raise ValueError(f'--cfg-options {key}={value!r}: {key} must be a number in [0, 1) '
                         '(a share of the samples)')
    return float(value)


def as_int(value: Any, key: str, minimum: Optional[int] = 0) -> int:
    """``value`` of the command-line key ``key`` as an integer (``minimum`` or more).

    Raises:
        ValueError: naming the key when ``value`` is not a whole number (``abc``, ``2.5``,
            ``True``) or is below ``minimum``.
    """
    ok = isinstance(value, int) and not isinstance(value, bool)
    if isinstance(value, float) and value.is_integer():
        value, ok = int(value), True
    if not ok:
        raise ValueError(f'--cfg-options {key}={value!r}: {key} must be an integer, got '
                         f'{value!r} ({type(value).__name__})')
    if minimum is not None and value < minimum:
        raise ValueError(f'--cfg-options {key}={value!r}: {key} must be {minimum} or more')
    return int(value)


def as_bool(value: Any, key: str) -> bool:
    """``value`` of the command-line key ``key`` as a bool (True / False only).

    Raises:
        ValueError: naming the key for anything else (``yes``, ``1``).
    """
    if not isinstance(value, bool):
        raise ValueError(f'--cfg-options {key}={value!r}: {key} must be True or False, got '
                         f'{value!r} ({type(value).__name__})')
    return value


def _noise(value, knob):
    if value is not None and not isinstance(value, dict):
        raise ValueError(f'--cfg-options {knob}={value!r}: {knob} must be a dict such as '
                         f'dict(sigma_t=0.2, sigma_r=0.5, seed=0) or {knob}.sigma_t=0.2')
    value = dict(value or {})
    unknown = set(value) - {'sigma_t', 'sigma_r', 'seed'}
    if unknown:
        raise KeyError(f'shorthand {knob!r}: unknown keys {sorted(unknown)} (sigma_t, sigma_r, '
                       'seed)')
    return value


def _ann_path(ds: dict) -> Optional[str]:
    ann = ds.get('ann_file')
    if ann is None:
        return None
    root = ds.get('data_root') or ''
    return ann if osp.isabs(ann) or not root else osp.join(root, ann)


def _is_past_traversal_dataset(type_) -> bool:
    """Whether a dataset config's ``type`` (name or class) is a PastTraversalDataset."""
    from mmdet3d.registry import DATASETS

    from ..datasets import PastTraversalDataset
    cls = type_ if isinstance(type_, type) else DATASETS.get(str(type_))
    return cls is not None and issubclass(cls, PastTraversalDataset)


def _apply_data(cfg, v):
    for name in TRAIN_LOADERS + TEST_LOADERS:
        for ds in leaf_datasets(cfg.get(name)):
            if v.get('data_root') is not None:
                ds['data_root'] = v['data_root']
            if v.get('raw_prefix') is not None:
                ds['data_prefix'] = dict(pts=v['raw_prefix'], img=v['raw_prefix'])
            key = 'train_ann_file' if name in TRAIN_LOADERS else 'test_ann_file'
            if v.get(key) is not None:
                ds['ann_file'] = v[key]
            if v.get('classes') is not None:
                ds.setdefault('metainfo', {})['classes'] = tuple(v['classes'])
            if name in TRAIN_LOADERS and v.get('min_train_lidar_pts') is not None:
                if not _is_past_traversal_dataset(ds.get('type')):
                    raise KeyError(f'shorthand min_train_lidar_pts: the training dataset '
                                   f'{ds.get("type")!r} has no min_lidar_pts (a '
                                   'PastTraversalDataset subclass has)')
                ds['min_lidar_pts'] = as_int(v['min_train_lidar_pts'], 'min_train_lidar_pts')
    if v.get('data_root') is None and v.get('test_ann_file') is None:
        return
    for loader, ev_name in _EVALUATORS.items():
        ev, ds = cfg.get(ev_name), next(iter(leaf_datasets(cfg.get(loader))), None)
        if isinstance(ev, dict) and ev.get('type') == 'AsyncDepthDetMetric' and ds is not None:
            ev['ann_file'] = _ann_path(ds)          # the metric scores its dataset's frames


def _apply_traversals(cfg, v):
    train_n = v.get('num_traversals')
    test_n = v.get('test_num_traversals')
    if train_n is not None:
        train_n = as_int(train_n, 'num_traversals')
    test_n = train_n if test_n is None else as_int(test_n, 'test_num_traversals')
    if train_n is not None:
        for t in find_transforms(cfg, 'LoadPastTraversals', 'train'):
            t['num_traversals'] = train_n
    if test_n is not None:
        for t in find_transforms(cfg, 'LoadPastTraversals', 'test'):
            t['num_traversals'] = test_n
    if v.get('traversal_dropout') is not None:
        share = as_share(v['traversal_dropout'], 'traversal_dropout')
        for t in _require(find_transforms(cfg, 'LoadPastTraversals', 'train'),
                          'traversal_dropout', 'LoadPastTraversals', 'train'):
            t['traversal_dropout'] = share
    for knob, which in (('train_past_noise', 'train'), ('past_noise', 'test')):
        if v.get(knob) is None:
            continue
        value = _noise(v[knob], knob)
        found = find_transforms(cfg, 'PastTraversalNoise', which)
        if not found and not (value.get('sigma_t') or value.get('sigma_r')):
            continue
        for t in _require(found, knob, 'PastTraversalNoise', which):
            t.update(value)
    if v.get('sync_depth') is not None:
        found = find_transforms(cfg, 'AsyncDepthRenderer')
        if as_bool(v['sync_depth'], 'sync_depth'):
            _require(found, 'sync_depth', 'AsyncDepthRenderer', 'train / test')
        for t in found:
            t['sync'] = bool(v['sync_depth'])
    if v.get('past_depth_reduce') is not None:
        if v['past_depth_reduce'] not in REDUCTIONS:
            raise ValueError(f'past_depth_reduce must be one of {sorted(REDUCTIONS)}, got '
                             f'{v["past_depth_reduce"]!r}')
        # like the depth-branch shorthands of the model, a no-op on a config without the branch
        # (a study applies its options to the baseline too)
        for t in find_transforms(cfg, 'AsyncDepthRenderer'):
            t['reduce'] = str(v['past_depth_reduce'])


def _apply_model(cfg, v):
    model = cfg.get('model')
    head = model.get('bbox_head') if isinstance(model, dict) else None
    if v.get('classes') is not None and isinstance(head, dict) and 'num_classes' in head:
        head['num_classes'] = len(v['classes'])
    if v.get('classes') is not None and isinstance(head, dict) and 'tasks' in head:
        # CenterHead: each task keeps its classes that are detected, in the shorthand's order
        keep = list(v['classes'])
        tasks = [dict(num_class=len(names), class_names=names) for names in
                 ([c for c in keep if c in t['class_names']] for t in head['tasks']) if names]
        missing = [c for c in keep if not any(c in t['class_names'] for t in tasks)]
        if missing:
            raise KeyError(f'shorthand classes: {missing} are in no task of the CenterHead')
        head['tasks'] = tasks
    if not isinstance(model, dict) or 'depth_featurizer' not in model:
        return
    kind = v.get('depth_featurizer_type')
    if kind is not None:
        table = cfg.get('depth_featurizers') or {}
        if kind not in table:
            raise KeyError(f'shorthand depth_featurizer_type={kind!r}: not a key of this config\'s '
                           f'depth_featurizers ({", ".join(table) or "none defined"})')
        model['depth_featurizer'] = copy.deepcopy(table[kind])
    feat = model['depth_featurizer']
    if v.get('depth_pool') is not None and 'pool' in feat:
        feat['pool'] = v['depth_pool']
    if v.get('depth_channels') is not None:
        if not isinstance(feat.get('neck'), dict):
            raise KeyError(f'shorthand depth_channels: the depth featurizer {feat.get("type")!r} '
                           'has no neck whose width it could set')
        feat['neck']['out_channels'] = as_int(v['depth_channels'], 'depth_channels', 1)
    if 'depth_featurizer_init' in v and isinstance(feat.get('backbone'), dict):
        path = v['depth_featurizer_init']
        if path is not None and not osp.isfile(path):
            raise FileNotFoundError(f'shorthand depth_featurizer_init: no checkpoint at {path!r} '
                                    '(a local file; nothing is downloaded)')
        feat['backbone']['init_cfg'] = (None if path is None else
                                        dict(type='Pretrained', checkpoint=path))


def _apply_schedule(cfg, v):
    n = v.get('max_iters')
    loop = cfg.get('train_cfg')
    if n is None or not isinstance(loop, dict) or 'max_iters' not in loop:
        return
    old, n = loop['max_iters'], as_int(n, 'max_iters', 1)
    loop['max_iters'] = n
    if loop.get('val_interval') is not None and (loop['val_interval'] == old
                                                 or loop['val_interval'] > n):
        loop['val_interval'] = n                 # validate at the end, as before
    scheds = cfg.get('param_scheduler') or []
    for s in scheds if isinstance(scheds, list) else [scheds]:
        if s.get('by_epoch', True) or s.get('end') != old:
            continue
        s['end'] = n
        if 'T_max' in s:
            s['T_max'] = n - s.get('begin', 0)


# the stock single-stage detectors and their class with the dense depth loss
_DEPTH_SUPERVISED = {'FCOSMono3D': 'DepthSupervisedFCOSMono3D',
                     'SMOKEMono3D': 'DepthSupervisedSMOKEMono3D'}
_WITH_DEPTH_SUPERVISION = ('AsyncDepthFCOSMono3D', 'AsyncDepthSMOKEMono3D',
                           'DepthSupervisedFCOSMono3D', 'DepthSupervisedSMOKEMono3D')


def _apply_supervision(cfg, v):
    value = v.get('depth_supervision')
    if value is None or value is False:             # dict() / True: on, the defaults
        return
    value = {} if value is True else dict(value)
    model = cfg.get('model')
    mtype = model.get('type') if isinstance(model, dict) else None
    if mtype in _DEPTH_SUPERVISED:
        model['type'] = _DEPTH_SUPERVISED[mtype]
    elif mtype not in _WITH_DEPTH_SUPERVISION:
        raise KeyError(f'shorthand depth_supervision: model type {mtype!r} has no dense '
                       f'depth loss (types that have: {", ".join(_WITH_DEPTH_SUPERVISION)}; '
                       f'stock ones that get it: {", ".join(_DEPTH_SUPERVISED)})')
    model['depth_supervision'] = dict(dict(model.get('depth_supervision') or {},
                                           type='DenseDepthHead'), **value)
    pre = model.get('data_preprocessor') or {}
    if pre.get('type') != 'AsyncDepthDataPreprocessor':
        raise KeyError('shorthand depth_supervision: the data preprocessor must be '
                       f'AsyncDepthDataPreprocessor (it pads the target), not {pre.get("type")!r}')
    pipelines = list(iter_pipelines(cfg, 'train'))
    _require(pipelines, 'depth_supervision', 'pipeline', 'train')
    for pipe in pipelines:
        packs = [i for i, t in enumerate(pipe) if t.get('type') == 'PackAsyncDepthInputs']
        if not packs:
            raise KeyError('shorthand depth_supervision: a training pipeline without '
                           'PackAsyncDepthInputs (it packs the target)')
        pack = pipe[packs[-1]]
        if not any(t.get('type') == 'RenderDepthTarget' for t in pipe):
            pipe.insert(packs[-1], dict(type='RenderDepthTarget'))
        if 'depth_target' not in pack['keys']:
            pack['keys'] = list(pack['keys']) + ['depth_target']


def _apply_all(cfg, values):
    _apply_data(cfg, values)
    _apply_traversals(cfg, values)
    _apply_model(cfg, values)
    _apply_supervision(cfg, values)
    _apply_schedule(cfg, values)


def split_shorthands(options: Optional[dict]) -> Tuple[dict, dict]:
    """``options`` (``--cfg-options``) split into (shorthands, options at full paths).

    A dotted key below a shorthand (``past_noise.sigma_t=0.2``) sets that key of it.
    """
    options = dict(options or {})
    short: Dict[str, Any] = {}
    for key in list(options):
        top, _, rest = str(key).partition('.')
        if top not in SHORTHANDS:
            continue
        value = options.pop(key)
        if not rest:
            short[top] = value
            continue
        node = short.setdefault(top, {})
        if not isinstance(node, dict):
            raise KeyError(f'--cfg-options {key!r}: {top!r} is given as a value and by keys')
        *parents, leaf = rest.split('.')
        for p in parents:
            node = node.setdefault(p, {})
        node[leaf] = value
    return short, options


def expand_shorthands(cfg: Config, shorthands: dict) -> Dict[str, Any]:
    """The ``--cfg-options`` at full paths that the shorthands stand for, in ``cfg``.

    Args:
        cfg (Config): A parsed config (other overrides merged).
        shorthands (dict): Keys of :data:`SHORTHANDS` and their values.

    Returns:
        dict: Full key paths (list items by index, ``a.b.0.c``) and values, to merge with
        ``cfg.merge_from_dict(..., allow_list_keys=True)``; a dict that loses keys comes
        whole, with ``_delete_=True``. A top-level key of the same name as the shorthand,
        where the config has one, is set too.

    Raises:
        KeyError: an unknown shorthand, or one whose target this config lacks (e.g. noise
            without a PastTraversalNoise step), or an unknown featurizer type.
    """
    unknown = sorted(set(shorthands) - set(SHORTHANDS))
    if unknown:
        raise KeyError(f'unknown shorthands {unknown}; known: {sorted(SHORTHANDS)}')
    old = plain(cfg.to_dict() if isinstance(cfg, Config) else dict(cfg))
    new = copy.deepcopy(old)
    _apply_all(new, shorthands)
    for k, value in shorthands.items():
        if k in new:
            new[k] = plain(value)
    return full_path_options(old, new)


def apply_shorthands(cfg: Config, shorthands: Optional[dict] = None) -> Config:
    """A copy of ``cfg`` with the shorthands' full-path options merged.

    Args:
        cfg (Config): A parsed config.
        shorthands (dict, optional): Keys of :data:`SHORTHANDS` and their values.

    Returns:
        Config: a new config; ``cfg`` is left as it is.
    """
    if not isinstance(cfg, (Config, ConfigDict, dict)):
        raise TypeError(f'apply_shorthands needs a Config, got {type(cfg).__name__}')
    out = copy.deepcopy(cfg if isinstance(cfg, Config) else Config(dict(cfg)))
    if shorthands:
        out.merge_from_dict(expand_shorthands(out, shorthands), allow_list_keys=True)
    return out

