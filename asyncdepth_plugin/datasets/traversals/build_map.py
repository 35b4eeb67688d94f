"""A traversal map from the raw Lyft tables and LiDAR files (SynthTown's Lyft layout too).

    build_lyft_map(root, map_dir, scenes=meta['scenes'])   # one split's drives

Drives already in the map are skipped, so running it again with more scenes appends
them (incrementally, see :mod:`.map`).
"""
import os.path as osp
from typing import Iterator, Optional, Sequence

import numpy as np
from tqdm import tqdm

from ..lidar_io import load_lidar_bin
from .map import MapDrive, TraversalMap

__all__ = ['lyft_drives', 'build_lyft_map']


def lyft_drives(root: str, scenes: Optional[Sequence[str]] = None) -> Iterator[MapDrive]:
    """The drives (scenes) of a Lyft tree ``root/v1.01-train``, keyframes only, in the
    order of the scene table; ``scenes`` picks some by name."""
    from lyft_dataset_sdk.lyftdataset import LyftDataset

    from ..converters.create import _scene_samples
    from ..converters.frames import sensor_poses
    data_root = osp.join(root, 'v1.01-train')
    table_dir = osp.join(data_root, 'v1.01-train')
    if not osp.isdir(table_dir):
        raise FileNotFoundError(f'Lyft tables {table_dir!r} not found (expected '
                                'ROOT/v1.01-train/v1.01-train/*.json)')
    db = LyftDataset(data_path=data_root, json_path=table_dir, verbose=False)
    wanted = None if scenes is None else set(scenes)
    if wanted is not None:
        missing = wanted - {s['name'] for s in db.scene}
        if missing:
            raise ValueError(f'{root}: scenes {sorted(missing)} are not in the scene table')
    for scene in db.scene:
        if wanted is not None and scene['name'] not in wanted:
            continue
        samples = _scene_samples(db, scene)
        e2g, l2g, paths = [], [], []
        for s in samples:
            l2e, ego, sd, _ = sensor_poses(db, s['data']['LIDAR_TOP'])
            e2g.append(ego)
            l2g.append(ego @ l2e)
            paths.append(osp.join(data_root, sd['filename']))
        yield MapDrive(name=scene['name'], tokens=[s['data']['LIDAR_TOP'] for s in samples],
                       timestamps=np.array([s['timestamp'] / 1e6 for s in samples]),
                       ego2global=np.stack(e2g), lidar2global=np.stack(l2g),
                       points=lambda i, paths=paths: load_lidar_bin(paths[i], 5))


def build_lyft_map(root: str, map_dir: str, scenes: Optional[Sequence[str]] = None,
                   progress: bool = True, **rules) -> dict:
    """Create (or extend) the map ``map_dir`` with the drives of a Lyft tree.

    Args:
        root (str): Raw root (holding ``v1.01-train``).
        map_dir (str): The map; created with ``rules`` (:meth:`TraversalMap.create`
            arguments) when absent.
        scenes (Sequence[str], optional): Drive names (e.g. an info file's
            ``metainfo['scenes']``: one split). Defaults to all.
        progress (bool): Progress bar.

    Returns:
        dict: ``appended``, ``skipped`` (mapped already), ``frames``, ``bytes``, ``km``.
    """
    try:
        tmap = TraversalMap(map_dir)
    except ValueError:
        if osp.exists(osp.join(map_dir, 'manifest.json')):
            raise
        tmap = TraversalMap.create(map_dir, **rules)
    stats = dict(appended=0, skipped=0, frames=0, bytes=0, km=0.0)
    for drive in tqdm(lyft_drives(root, scenes), disable=not progress, unit='drive',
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
