"""A traversal map from the raw tables and LiDAR files of a Lyft or Ithaca365 tree
(SynthTown's layouts too).

    build_map('lyft', root, map_dir, scenes=history_scenes(meta))   # one split's history
    build_map('ithaca365', root, map_dir, scenes=history_scenes(meta))

Drives already in the map are skipped, so running it again with more scenes appends
them (incrementally, see :mod:`.map`). A new map gets the dataset's selection rules
(:data:`MAP_RULES`: the index's for that dataset) unless ``rules`` say otherwise; the map
answers with the distance rule, which gives the index's Ithaca365 answer where every drive
has a frame at each place (SynthTown's Ithaca365 layout; see :mod:`.map`).

One writer per map: the build claims ``map_dir`` (``map_dir.lock``,
:mod:`...utils.output_claim`), so a second build of the same map stops at once naming the
first; the temporaries of writes a killed build interrupted are deleted when the next
build starts, and on SIGTERM.
"""
import os.path as osp
from typing import Callable, Dict, Iterator, List, Optional, Sequence

import numpy as np
from tqdm import tqdm

from ...utils.atomic_io import remove_temporaries
from ...utils.output_claim import claim_output, release_output
from ..ithaca365_tables import (
    ITHACA_HISTORY_SPLITS,
    ITHACA_POINT_COLUMNS,
    Ithaca365Tables,
    default_offsets,
)
from ..lidar_io import load_lidar_bin
from ..lyft_tables import LYFT_POINT_COLUMNS, open_lyft_tables
from ..nuscenes_tables import pick_scenes, scene_samples, sensor_poses
from ..source_kind import raw_source_kind
from .map import MapDrive, MapError, TraversalMap

__all__ = ['lyft_drives', 'ithaca365_drives', 'build_map', 'build_lyft_map',
           'build_ithaca365_map', 'history_scenes', 'MAP_DATASETS', 'MAP_RULES']

# the index's selection rules per dataset (tools/create_data.py's defaults)
MAP_RULES = {'lyft': dict(offsets=(0.0, -20.0, 20.0), rank_by='distance', max_candidates=None),
             'ithaca365': dict(offsets=(0.0, 20.0, 40.0), rank_by='hgt_stdev',
                               max_candidates=20)}      # offsets: SynthTown's 0 10 20


def _drive(db, name: str, samples: List[dict], data_root: str, num_cols: int,
           accurate=None, hgt_stdev=None) -> MapDrive:
    e2g, l2g, paths, tokens = [], [], [], []
    for s in samples:
        l2e, ego, sd, _ = sensor_poses(db, s['data']['LIDAR_TOP'])
        e2g.append(ego)
        l2g.append(ego @ l2e)
        paths.append(osp.join(data_root, sd['filename']))
        tokens.append(sd['token'])
    return MapDrive(name=name, tokens=tokens,
                    timestamps=np.array([s['timestamp'] / 1e6 for s in samples]),
                    ego2global=np.stack(e2g), lidar2global=np.stack(l2g),
                    points=lambda i: load_lidar_bin(paths[i], num_cols),
                    accurate=accurate, hgt_stdev=hgt_stdev)


def lyft_drives(root: str, scenes: Optional[Sequence[str]] = None) -> Iterator[MapDrive]:
    """The drives (scenes) of a Lyft tree ``root/v1.01-train``, keyframes only, in the
    order of the scene table; ``scenes`` picks some by name."""
    tables = open_lyft_tables(root)
    for scene in pick_scenes(tables.db.scene, scenes, root):
        yield _drive(tables.db, scene['name'], scene_samples(tables.db, scene),
                     tables.data_root, LYFT_POINT_COLUMNS)


def ithaca365_drives(root: str, scenes: Optional[Sequence[str]] = None
                     ) -> Iterator[MapDrive]:
    """The drives (scenes, one per date) of an Ithaca365 tree ``root/v1.1``, keyframes
    only, in the order of the scene table, with each frame's localisation flag
    (``bestpos`` pos_type >= 56) and height std; ``scenes`` picks some by name."""
    db = Ithaca365Tables(root)
    for scene in pick_scenes(db.scene, scenes, db.table_dir):
        samples = scene_samples(db, scene)
        lidar = [db.lidar_of(s) for s in samples]
        yield _drive(db, scene['name'], samples, root, ITHACA_POINT_COLUMNS,
                     accurate=np.array([db.is_accurate(sd) for sd in lidar]),
                     hgt_stdev=np.array([db.hgt_stdev(sd) for sd in lidar]))


MAP_DATASETS: Dict[str, Callable[..., Iterator[MapDrive]]] = {
    'lyft': lyft_drives, 'ithaca365': ithaca365_drives}


def history_scenes(metainfo: dict, where: str = 'the info file') -> List[str]:
    """The drives a split's samples take their traversals from, by the ``metainfo`` of
    its info file: the split's own scenes (Lyft, and any ``split none`` output); for an
    Ithaca365 split, the scenes of the splits its history may come from (a test sample's
    traversals come from the train dates too).

    Raises:
        ValueError: naming ``where`` when the metainfo lacks the scene lists (an info
            file made before they were recorded: make it again with tools/create_data.py).
    """
    need = ['scenes', 'dataset', 'split']
    if metainfo.get('dataset') == 'ithaca365' and metainfo.get('split') != 'all':
        need += ['train_dates', 'test_dates']
    missing = [k for k in need if k not in metainfo]
    if missing:
        raise ValueError(f'{where} lacks metainfo {missing}: make it again with '
                         'tools/create_data.py')
    excluded = set(metainfo.get('excluded_history_scenes') or ())   # never history
    if metainfo['dataset'] != 'ithaca365' or metainfo['split'] == 'all':
        return [s for s in metainfo['scenes'] if s not in excluded]
    dates = dict(train=metainfo['train_dates'], test=metainfo['test_dates'])
    return [d for split in ITHACA_HISTORY_SPLITS[metainfo['split']] for d in dates[split]
            if d not in excluded]


def _default_rules(dataset: str, root: str) -> dict:
    """The index's rules of ``dataset``: Ithaca365's offsets are the authors' on the real
    dataset and the paper's on a SynthTown tree, as tools/create_data.py's."""
    rules = dict(MAP_RULES[dataset])
    if dataset == 'ithaca365':
        rules['offsets'] = default_offsets(raw_source_kind(root))
    return rules


def _open_or_create(dataset: str, root: str, map_dir: str, rules: dict) -> TraversalMap:
    try:
        tmap = TraversalMap(map_dir)
    except MapError:
        if osp.exists(osp.join(map_dir, 'manifest.json')):
            raise
        return TraversalMap.create(map_dir, **dict(_default_rules(dataset, root), **rules))
    for key, value in rules.items():           # the rules asked for are the map's
        have = tmap.manifest['rules'].get(key, tmap.manifest.get(key))
        want = [float(v) for v in value] if key == 'offsets' else value
        if have != want:
            raise MapError(f'traversal map {map_dir} has {key}={have!r}, not the {want!r} '
                           'asked for: map these drives into another folder')
    return tmap


def build_map(dataset: str, root: str, map_dir: str, scenes: Optional[Sequence[str]] = None,
              progress: bool = True, **rules) -> dict:
    """Create (or extend) the map ``map_dir`` with the drives of a Lyft or Ithaca365 tree.

    Args:
        dataset (str): 'lyft' or 'ithaca365'.
        root (str): Raw root (holding ``v1.01-train`` or ``v1.1``).
        map_dir (str): The map; created when absent, with the dataset's rules
            (:data:`MAP_RULES`) updated by ``rules`` (:meth:`TraversalMap.create`
            arguments). Rules given for an existing map must be its own.
        scenes (Sequence[str], optional): Drive names (e.g. :func:`history_scenes` of an
            info file's metainfo). Defaults to all.
        progress (bool): Progress bar.

    Returns:
        dict: ``appended``, ``skipped`` (mapped already), ``frames``, ``bytes``, ``km``.

    Raises:
        ValueError: for an unknown dataset; :class:`MapError` for rules other than the
            existing map's; :class:`~...utils.output_claim.OutputBusyError` when another
            live process builds the same map.
    """
    if dataset not in MAP_DATASETS:
        raise ValueError(f"dataset must be one of {sorted(MAP_DATASETS)}, got {dataset!r}")
    claim_output(map_dir, folders=[map_dir])
    try:
        if osp.isdir(map_dir):
            remove_temporaries(map_dir)          # of writes a killed build interrupted
        return _append_drives(dataset, root, map_dir, scenes, progress, rules)
    finally:
        release_output(map_dir)


def _append_drives(dataset, root, map_dir, scenes, progress, rules) -> dict:
    tmap = _open_or_create(dataset, root, map_dir, rules)
    stats = dict(appended=0, skipped=0, frames=0, bytes=0, km=0.0)
    for drive in tqdm(MAP_DATASETS[dataset](root, scenes), disable=not progress, unit='drive',
                      total=None if scenes is None else len(scenes), desc='traversal map'):
        if drive.name in tmap.manifest['drives']:
            stats['skipped'] += 1
            continue
        s = tmap.append_drive(drive)
        stats['appended'] += 1
        stats['frames'] += s['frames']
        stats['bytes'] += s['bytes']
        stats['km'] += s['km']
    return stats


def build_lyft_map(root: str, map_dir: str, scenes: Optional[Sequence[str]] = None,
                   progress: bool = True, **rules) -> dict:
    """:func:`build_map` of a Lyft tree."""
    return build_map('lyft', root, map_dir, scenes, progress, **rules)


def build_ithaca365_map(root: str, map_dir: str, scenes: Optional[Sequence[str]] = None,
                        progress: bool = True, **rules) -> dict:
    """:func:`build_map` of an Ithaca365 tree."""
    return build_map('ithaca365', root, map_dir, scenes, progress, **rules)
