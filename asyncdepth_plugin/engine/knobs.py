"""Experiment knobs: one top-level config key per ablation, written into what it controls.

mmengine resolves a config's variables when it parses the file, so ``--cfg-options
num_traversals=2`` alone would change the top-level value and nothing that was built
from it. The plugin's configs therefore declare their knobs as top-level keys and set
``runner_type = 'AsyncDepthRunner'``; that runner (and ``tools/ablate.py``) calls
:func:`apply_knobs` after the overrides and before anything is built, so the dumped config
and the built pipelines and model agree. mmdet3d's own ``tools/train.py`` and
``tools/test.py`` build the runner from ``runner_type`` too.

Every knob is optional; a config without a key is left as it is. The table below is
:data:`KNOBS`; README.md lists the command lines.
"""
import copy
import os.path as osp
from typing import Iterator, List, Optional

from mmengine.config import Config, ConfigDict

from ..ops import REDUCTIONS

__all__ = ['KNOBS', 'apply_knobs', 'iter_pipelines', 'find_transforms']

KNOBS = {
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

_TRAIN_LOADERS = ('train_dataloader', )
_TEST_LOADERS = ('val_dataloader', 'test_dataloader')
_EVALUATORS = {'val_dataloader': 'val_evaluator', 'test_dataloader': 'test_evaluator'}


def _datasets(loader: dict) -> Iterator[dict]:
    """The dataset config of a dataloader and those wrapped in it (RepeatDataset, ...)."""
    ds = loader.get('dataset') if isinstance(loader, dict) else None
    while isinstance(ds, dict):
        yield ds
        for inner in ds.get('datasets', []) or []:
            yield from _datasets(dict(dataset=inner))
        ds = ds.get('dataset')


def iter_pipelines(cfg: Config, which: str = 'all') -> Iterator[List[dict]]:
    """The pipelines (lists of transform configs) of the dataloaders.

    Args:
        cfg (Config): The config.
        which (str): 'train', 'test' (val and test) or 'all'.
    """
    names = dict(train=_TRAIN_LOADERS, test=_TEST_LOADERS,
                 all=_TRAIN_LOADERS + _TEST_LOADERS)[which]
    for name in names:
        for ds in _datasets(cfg.get(name) or {}):
            if isinstance(ds.get('pipeline'), list):
                yield ds['pipeline']


def find_transforms(cfg: Config, type_name: str, which: str = 'all') -> List[dict]:
    """Every transform config of type ``type_name`` in the chosen pipelines."""
    return [t for p in iter_pipelines(cfg, which) for t in p
            if isinstance(t, dict) and t.get('type') == type_name]


def _require(found: list, knob: str, what: str, which: str) -> list:
    if not found:
        raise KeyError(f'knob {knob!r}: the {which} pipelines have no {what}; this config '
                       'has no AsyncDepth branch there')
    return found


def _noise(value, knob):
    value = dict(value or {})
    unknown = set(value) - {'sigma_t', 'sigma_r', 'seed'}
    if unknown:
        raise KeyError(f'knob {knob!r}: unknown keys {sorted(unknown)} (sigma_t, sigma_r, '
                       'seed)')
    return value


def _ann_path(ds: dict) -> Optional[str]:
    ann = ds.get('ann_file')
    if ann is None:
        return None
    root = ds.get('data_root') or ''
    return ann if osp.isabs(ann) or not root else osp.join(root, ann)


def _leaf_datasets(loader):
    """The datasets that read an info file (not wrappers such as RepeatDataset)."""
    return [ds for ds in _datasets(loader or {}) if 'ann_file' in ds]


def _is_past_traversal_dataset(type_) -> bool:
    """Whether a dataset config's ``type`` (name or class) is a PastTraversalDataset."""
    from mmdet3d.registry import DATASETS

    from ..datasets import PastTraversalDataset
    cls = type_ if isinstance(type_, type) else DATASETS.get(str(type_))
    return cls is not None and issubclass(cls, PastTraversalDataset)


def _apply_data(cfg):
    for name in _TRAIN_LOADERS + _TEST_LOADERS:
        for ds in _leaf_datasets(cfg.get(name)):
            if cfg.get('data_root') is not None:
                ds['data_root'] = cfg.data_root
            if cfg.get('raw_prefix') is not None:
                ds['data_prefix'] = dict(pts=cfg.raw_prefix, img=cfg.raw_prefix)
            key = 'train_ann_file' if name in _TRAIN_LOADERS else 'test_ann_file'
            if cfg.get(key) is not None:
                ds['ann_file'] = cfg[key]
            if cfg.get('classes') is not None:
                ds.setdefault('metainfo', {})['classes'] = tuple(cfg.classes)
            if name in _TRAIN_LOADERS and cfg.get('min_train_lidar_pts') is not None:
                if not _is_past_traversal_dataset(ds.get('type')):
                    raise KeyError(f'knob min_train_lidar_pts: the training dataset '
                                   f'{ds.get("type")!r} has no min_lidar_pts (a '
                                   'PastTraversalDataset subclass has)')
                ds['min_lidar_pts'] = int(cfg.min_train_lidar_pts)
    for loader, ev_name in _EVALUATORS.items():
        ev, ds = cfg.get(ev_name), next(iter(_leaf_datasets(cfg.get(loader))), None)
        if not isinstance(ev, dict) or ev.get('type') != 'AsyncDepthDetMetric' or ds is None:
            continue
        path = _ann_path(ds)
        if ev.get('ann_file') is None:
            ev['ann_file'] = path
        elif path is not None and osp.normpath(ev['ann_file']) != osp.normpath(path):
            raise ValueError(f'{ev_name}.ann_file is {ev["ann_file"]!r} but {loader} reads '
                             f'{path!r}: the metric would score the predictions against '
                             'other frames. Leave the evaluator\'s ann_file unset (it follows '
                             'the dataset) or make them equal')


def _apply_traversals(cfg):
    train_n = cfg.get('num_traversals')
    test_n = cfg.get('test_num_traversals')
    test_n = train_n if test_n is None else test_n
    if train_n is not None:
        for t in find_transforms(cfg, 'LoadPastTraversals', 'train'):
            t['num_traversals'] = int(train_n)
    if test_n is not None:
        for t in find_transforms(cfg, 'LoadPastTraversals', 'test'):
            t['num_traversals'] = int(test_n)
    for knob, which in (('train_past_noise', 'train'), ('past_noise', 'test')):
        if cfg.get(knob) is None:
            continue
        value = _noise(cfg[knob], knob)
        found = find_transforms(cfg, 'PastTraversalNoise', which)
        if not found and not (value.get('sigma_t') or value.get('sigma_r')):
            continue
        for t in _require(found, knob, 'PastTraversalNoise', which):
            t.update(value)
    if cfg.get('sync_depth') is not None:
        found = find_transforms(cfg, 'AsyncDepthRenderer')
        if cfg.sync_depth:
            _require(found, 'sync_depth', 'AsyncDepthRenderer', 'train / test')
        for t in found:
            t['sync'] = bool(cfg.sync_depth)
    if cfg.get('past_depth_reduce') is not None:
        if cfg.past_depth_reduce not in REDUCTIONS:
            raise ValueError(f'past_depth_reduce must be one of {sorted(REDUCTIONS)}, got '
                             f'{cfg.past_depth_reduce!r}')
        # like the depth-branch knobs of the model, a no-op on a config without the branch
        # (a study applies its options to the baseline too)
        for t in find_transforms(cfg, 'AsyncDepthRenderer'):
            t['reduce'] = str(cfg.past_depth_reduce)


def _apply_model(cfg):
    model = cfg.get('model')
    head = model.get('bbox_head') if isinstance(model, dict) else None
    if cfg.get('classes') is not None and isinstance(head, dict) and 'num_classes' in head:
        head['num_classes'] = len(cfg.classes)
    if cfg.get('classes') is not None and isinstance(head, dict) and 'tasks' in head:
        # CenterHead: each task keeps its classes that are detected, in the knob's order
        keep = list(cfg.classes)
        tasks = [dict(num_class=len(names), class_names=names) for names in
                 ([c for c in keep if c in t['class_names']] for t in head['tasks']) if names]
        missing = [c for c in keep if not any(c in t['class_names'] for t in tasks)]
        if missing:
            raise KeyError(f'knob classes: {missing} are in no task of the CenterHead')
        head['tasks'] = tasks
    if not isinstance(model, dict) or 'depth_featurizer' not in model:
        return
    kind = cfg.get('depth_featurizer_type')
    if kind is not None:
        table = cfg.get('depth_featurizers') or {}
        if kind not in table:
            raise KeyError(f'knob depth_featurizer_type={kind!r}: not a key of this config\'s '
                           f'depth_featurizers ({", ".join(table) or "none defined"})')
        model['depth_featurizer'] = copy.deepcopy(table[kind])
    feat = model['depth_featurizer']
    if cfg.get('depth_pool') is not None and 'pool' in feat:
        feat['pool'] = cfg.depth_pool
    if cfg.get('depth_channels') is not None:
        if not isinstance(feat.get('neck'), dict):
            raise KeyError(f'knob depth_channels: the depth featurizer {feat.get("type")!r} '
                           'has no neck whose width it could set')
        feat['neck']['out_channels'] = int(cfg.depth_channels)
    if 'depth_featurizer_init' in cfg and isinstance(feat.get('backbone'), dict):
        path = cfg.depth_featurizer_init
        if path is not None and not osp.isfile(path):
            raise FileNotFoundError(f'knob depth_featurizer_init: no checkpoint at {path!r} '
                                    '(a local file; nothing is downloaded)')
        feat['backbone']['init_cfg'] = (None if path is None else
                                        dict(type='Pretrained', checkpoint=path))


def _apply_schedule(cfg):
    n = cfg.get('max_iters')
    loop = cfg.get('train_cfg')
    if n is None or not isinstance(loop, dict) or 'max_iters' not in loop:
        return
    old, n = loop['max_iters'], int(n)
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


def _apply_supervision(cfg):
    value = cfg.get('depth_supervision')
    if value is None or value is False:             # dict() / True: on, the defaults
        return
    value = {} if value is True else dict(value)
    model = cfg.get('model')
    if not isinstance(model, dict) or 'bbox_head' not in model:
        raise KeyError('knob depth_supervision: the model has no bbox_head (single-stage '
                       'image detectors only: FCOS3D, SMOKE and their AsyncDepth versions)')
    if model.get('type') == 'DepthSupervisedDetector':          # applied before
        model['depth_supervision'].update(value)
    else:
        base = model.get('type')
        if base == 'AsyncDepthDetector':
            raise KeyError("knob depth_supervision: name the composed class (e.g. "
                           "type='AsyncDepthSMOKEMono3D') instead of AsyncDepthDetector")
        cfg['model'] = dict(model, type='DepthSupervisedDetector', base=base,
                            depth_supervision=dict(dict(type='DenseDepthHead'), **value))
    pre = cfg.model.get('data_preprocessor') or {}
    if pre.get('type') != 'AsyncDepthDataPreprocessor':
        raise KeyError('knob depth_supervision: the data preprocessor must be '
                       f'AsyncDepthDataPreprocessor (it pads the target), not {pre.get("type")!r}')
    pipelines = list(iter_pipelines(cfg, 'train'))
    _require(pipelines, 'depth_supervision', 'pipeline', 'train')
    for pipe in pipelines:
        packs = [i for i, t in enumerate(pipe) if t.get('type') == 'PackAsyncDepthInputs']
        if not packs:
            raise KeyError('knob depth_supervision: a training pipeline without '
                           'PackAsyncDepthInputs (it packs the target)')
        pack = pipe[packs[-1]]
        if not any(t.get('type') == 'RenderDepthTarget' for t in pipe):
            pipe.insert(packs[-1], dict(type='RenderDepthTarget'))
        if 'depth_target' not in pack['keys']:
            pack['keys'] = list(pack['keys']) + ['depth_target']


def apply_knobs(cfg: Config) -> Config:
    """Write the config's knobs (:data:`KNOBS`) into its pipelines, model, evaluators and
    schedule, in place.

    Args:
        cfg (Config): A parsed config, overrides merged.

    Returns:
        Config: ``cfg``.

    Raises:
        KeyError: a knob whose target this config lacks (e.g. noise without a
            PastTraversalNoise step), or an unknown featurizer type.
        ValueError: an evaluator's ``ann_file`` that is not its dataset's.
    """
    if not isinstance(cfg, (Config, ConfigDict, dict)):
        raise TypeError(f'apply_knobs needs a Config, got {type(cfg).__name__}')
    _apply_data(cfg)
    _apply_traversals(cfg)
    _apply_model(cfg)
    _apply_supervision(cfg)
    _apply_schedule(cfg)
    return cfg
