"""The traversal map: past drives queried by the car's pose and time, for deployment.

The offline index (:mod:`.index`) picks each dataset sample's traversals once; a car on
the road needs them from its pose and the current time instead. The map keeps every
keyframe of every mapped drive (pose, time, localisation flag, LiDAR points) and answers
``query(ego2global, timestamp, n)`` with the traversals that
:func:`~.index.build_traversal_index` would choose under ``history='past'`` with the same
rules (:func:`~.index.drive_traversal`, :func:`~.index.rank_traversals`: distance limit,
along-road offsets, ranking, localisation accuracy). Candidate drives come from the tiles
around the pose; the rules then read each candidate's whole frame table, so a tile border
changes nothing.

The folder's files and their format: :mod:`.map_files`. Queries read the folder through
:mod:`mmengine.fileio` (``backend_args`` as in mmdet3d's loaders: a map on object storage
answers as it does on the local disk); :meth:`TraversalMap.create` and
:meth:`TraversalMap.append_drive` write to the local disk only.

Appending is incremental (nothing already mapped is rewritten but the touched tiles).
Ithaca365's location-token candidates have no pose equivalent: the map applies the
distance rule (Lyft's) only, with the Ithaca365 ranking (height std) and cap. Where every
drive has one frame at each place and the places are farther apart than the lateral
spread of the drives (SynthTown's Ithaca365 layout), the nearest frame is the one at the
sample's place and the answer is the index's (tested).

Shapes: F frames of a drive, K keyframes of a tile, P points.
"""
import json
import os.path as osp
from dataclasses import dataclass, field
from typing import Callable, Dict, Iterable, List, Optional, Sequence, Tuple

import numpy as np
from mmengine import fileio
from mmengine.logging import print_log

from .index import DriveTable, drive_traversal, rank_traversals
from .map_files import (
    MANIFEST,
    MAP_VERSION,
    MapError,
    check_drive_name,
    drive_files,
    is_local,
    load_npz,
    make_map_dirs,
    new_manifest,
    read_manifest,
    read_map_file,
    read_points,
    tile_file,
    write_manifest,
    write_npz,
    write_points,
)

__all__ = ['TraversalMap', 'MapDrive', 'MapAnswer', 'MapError', 'MAP_VERSION']


@dataclass
class MapDrive:
    """One drive to append.

    Args:
        name (str): Drive (scene) name; letters, digits, ``._-``.
        tokens (Sequence[str]): (F,) keyframe tokens, in time order.
        timestamps (np.ndarray): (F,) recording times (s).
        ego2global (np.ndarray): (F, 4, 4) ego poses (their xy is what the rules read).
        lidar2global (np.ndarray): (F, 4, 4) LiDAR poses (the points' frame).
        points (Callable[[int], np.ndarray]): Frame number -> (P, >=3) points in that
            frame's LiDAR frame (called once per frame while appending).
        accurate (np.ndarray, optional): (F,) localisation flags. Defaults to all True.
        hgt_stdev (np.ndarray, optional): (F,) localisation height std. Defaults to 0.
    """
    name: str
    tokens: Sequence[str]
    timestamps: np.ndarray
    ego2global: np.ndarray
    lidar2global: np.ndarray
    points: Callable[[int], np.ndarray]
    accurate: Optional[np.ndarray] = None
    hgt_stdev: Optional[np.ndarray] = None


@dataclass
class MapAnswer:
    """What a query returns.

    Attributes:
        traversals (list[dict]): Up to n traversals, best first: ``scene``, ``frames``
            (tokens, one per offset), ``timestamps``, ``distance``, ``hgt_stdev``.
        points (list[list[tuple[np.ndarray, np.ndarray]]]): Per traversal, per frame:
            points (P, 3) float32 in that frame's LiDAR frame and its lidar2global (4, 4)
            (empty when the query asked for no points).
        mask (np.ndarray): (n,) bool, True for the slots that hold a traversal.
        reason (str, optional): Why fewer than n, when so.
    """
    traversals: List[dict]
    points: List[List[Tuple[np.ndarray, np.ndarray]]]
    mask: np.ndarray
    reason: Optional[str] = None
    timings: Dict[str, float] = field(default_factory=dict)


class TraversalMap:
    """A traversal map folder, opened for queries and appends.

    Args:
        map_dir (str): The folder (made by :meth:`create`): a local path, or a URI of any
            :mod:`mmengine.fileio` backend (a copy of a folder made locally).
        backend_args (dict, optional): Arguments of the storage backend the map is read
            through, as mmdet3d's loaders take them (e.g. ``dict(backend='petrel')``).
            Defaults to None: inferred from the path's prefix (the local disk for plain
            paths). Off the local disk, a drive's points file is read whole on its first
            query and kept in memory (the backends read whole files); appending needs
            the local disk.

    Raises:
        MapError: naming the manifest when it is missing or unreadable.
    """

    def __init__(self, map_dir: str, backend_args: Optional[dict] = None):
        self.map_dir = map_dir
        self.backend_args = backend_args
        self.manifest = read_manifest(map_dir, backend_args)
        self.rules = self.manifest['rules']
        self.tile_size = float(self.manifest['tile_size'])
        self._local = is_local(map_dir, backend_args)
        self._tiles: Dict[str, dict] = {}
        self._drives: Dict[str, Tuple[DriveTable, dict]] = {}
        self._points: Dict[str, bytes] = {}
        self._logged = set()

    def _path(self, rel: str) -> str:
        """A file of the map, joined as its storage backend joins paths."""
        return fileio.join_path(self.map_dir, rel, backend_args=self.backend_args)

    # ---------------------------------------------------------------- building
    @classmethod
    def create(cls, map_dir: str, offsets: Sequence[float] = (0.0, -20.0, 20.0),
               max_dist: float = 3.0, offset_tolerance: float = 3.0,
               rank_by: str = 'distance', max_candidates: Optional[int] = None,
               tile_size: float = 50.0, step: float = 0.01) -> 'TraversalMap':
        """An empty map with the selection rules of the index (Lyft's by default), in a
        local folder.

        Raises:
            MapError: when ``map_dir`` already holds a map.
        """
        if osp.exists(osp.join(map_dir, MANIFEST)):
            raise MapError(f'{map_dir} already holds a traversal map (append drives to it)')
        if tile_size < max_dist:
            raise ValueError(f'tile_size ({tile_size}) must be >= max_dist ({max_dist})')
        rank_traversals([], rank_by)                        # checks the name
        make_map_dirs(map_dir)
        write_manifest(map_dir, new_manifest(offsets, max_dist, offset_tolerance, rank_by,
                                             max_candidates, tile_size, step))
        return cls(map_dir)

    def _tile_key(self, xy: np.ndarray) -> np.ndarray:
        return np.floor(np.asarray(xy) / self.tile_size).astype(np.int64)

    def append_drive(self, drive: MapDrive) -> dict:
        """Add one drive: its files first, then new generations of the tiles it touches,
        then the manifest (the only step that makes it visible).

        The map must be a local folder (opened without a storage backend other than the
        local disk).

        Returns:
            dict: ``frames``, ``bytes`` (its files), ``tiles`` touched, ``km`` driven.

        Raises:
            MapError: naming the drive when it is mapped already or malformed, and the
                folder when it is not on the local disk.
        """
        if not self._local:
            raise MapError(f'traversal map {self.map_dir} is not on the local disk '
                           f'(backend_args={self.backend_args}): drives are appended to a '
                           'local map, which is then copied to the storage')
        m = self.manifest
        check_drive_name(drive.name)
        if drive.name in m['drives']:
            raise MapError(f'drive {drive.name!r} is in the map already ({self.map_dir})')
        n = len(drive.tokens)
        e2g = np.asarray(drive.ego2global, np.float64).reshape(n, 4, 4)
        l2g = np.asarray(drive.lidar2global, np.float64).reshape(n, 4, 4)
        ts = np.asarray(drive.timestamps, np.float64).reshape(n)
        if n == 0 or not np.all(np.isfinite(ts)):
            raise MapError(f'drive {drive.name!r}: no frames or non-finite timestamps')
        if np.any(np.diff(ts) <= 0):
            raise MapError(f'drive {drive.name!r}: timestamps are not increasing')
        acc = np.ones(n, bool) if drive.accurate is None else np.asarray(drive.accurate, bool)
        hgt = np.zeros(n) if drive.hgt_stdev is None else np.asarray(drive.hgt_stdev, float)
        xy = e2g[:, :2, 3].copy()
        table_rel, pts_rel = drive_files(drive.name)
        starts = write_points(osp.join(self.map_dir, pts_rel), drive.points, l2g, m['step'])
        table_path = osp.join(self.map_dir, table_rel)
        crc_table = write_npz(table_path, tokens=np.asarray(list(drive.tokens), dtype=str),
                               timestamps=ts, xy=xy, lidar2global=l2g, accurate=acc,
                               hgt_stdev=hgt, starts=starts)
        number = len(m['drive_order'])
        gen = m['generation'] + 1
        keys = self._tile_key(xy)
        new_tiles = {}
        for key in {tuple(k) for k in keys}:
            sel = np.flatnonzero((keys[:, 0] == key[0]) & (keys[:, 1] == key[1]))
            name = f'{key[0]}_{key[1]}'
            old = self._tile(name) if name in m['tiles'] else None
            drv = np.full(len(sel), number, np.int32)
            frm = sel.astype(np.int32)
            txy = xy[sel]
            if old is not None:
                drv = np.concatenate([old['drive'], drv])
                frm = np.concatenate([old['frame'], frm])
                txy = np.concatenate([old['xy'], txy])
            rel = tile_file(name, gen)
            crc = write_npz(osp.join(self.map_dir, rel), drive=drv, frame=frm, xy=txy)
            new_tiles[name] = dict(file=rel, crc=crc, frames=int(len(drv)))
        km = float(np.linalg.norm(np.diff(xy, axis=0), axis=1).sum() / 1000)
        nbytes = int(starts[-1]) + osp.getsize(table_path)
        manifest = json.loads(json.dumps(m))
        manifest['generation'] = gen
        manifest['drive_order'].append(drive.name)
        manifest['drives'][drive.name] = dict(
            table=table_rel, table_crc=crc_table, points=pts_rel, frames=n,
            t_min=float(ts[0]), t_max=float(ts[-1]), km=km, bytes=nbytes)
        manifest['tiles'].update(new_tiles)
        write_manifest(self.map_dir, manifest)
        self.manifest = manifest
        for name in new_tiles:
            self._tiles.pop(name, None)
        return dict(frames=n, bytes=nbytes, tiles=len(new_tiles), km=km)

    # ---------------------------------------------------------------- reading
    def _load_npz(self, rel: str, crc: int, what: str) -> dict:
        return load_npz(self._path(rel), crc, what, self.backend_args)

    def _tile(self, name: str) -> dict:
        t = self._tiles.get(name)
        if t is None:
            info = self.manifest['tiles'][name]
            t = self._tiles[name] = self._load_npz(info['file'], info['crc'], 'tile')
        return t

    def drive(self, name: str) -> DriveTable:
        """The frame table of a mapped drive, as the index rules read it."""
        hit = self._drives.get(name)
        if hit is None:
            info = self.manifest['drives'][name]
            z = self._load_npz(info['table'], info['table_crc'], 'drive table')
            table = DriveTable(name, [str(t) for t in z['tokens']], z['xy'], z['timestamps'],
                               z['accurate'], z['hgt_stdev'])
            hit = self._drives[name] = (table, z)
        return hit[0]

    def frame_points(self, name: str, index: int) -> Tuple[np.ndarray, np.ndarray]:
        """Points (P, 3) float32 of frame ``index`` of drive ``name``, its own LiDAR
        frame, and its lidar2global (4, 4)."""
        self.drive(name)
        z = self._drives[name][1]
        a, b = int(z['starts'][index]), int(z['starts'][index + 1])
        path = self._path(self.manifest['drives'][name]['points'])
        content = None
        if not self._local:
            content = self._points.get(name)
            if content is None:
                content = self._points[name] = read_map_file(path, 'points',
                                                             self.backend_args)
        return read_points(path, a, b, index, self.backend_args, content)

    def preload(self) -> 'TraversalMap':
        """Read every tile and drive table now (checksums included), so that queries
        touch no file but the points they decode."""
        for name in self.manifest['tiles']:
            self._tile(name)
        for name in self.manifest['drives']:
            self.drive(name)
        return self

    @property
    def num_frames(self) -> int:
        return sum(d['frames'] for d in self.manifest['drives'].values())

    def extent(self) -> Optional[Tuple[float, float, float, float]]:
        """(x_min, y_min, x_max, y_max) in metres of the tiles that hold mapped
        keyframes (global frame; tile granularity), None for an empty map."""
        keys = [tuple(int(v) for v in name.split('_')) for name in self.manifest['tiles']]
        if not keys:
            return None
        k = np.asarray(keys, np.float64)
        lo, hi = k.min(0) * self.tile_size, (k.max(0) + 1) * self.tile_size
        return float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])

    def time_span(self) -> Optional[Tuple[float, float]]:
        """(first, last) keyframe time (s) over the mapped drives, None for an empty map."""
        drives = self.manifest['drives'].values()
        if not drives:
            return None
        return (float(min(d['t_min'] for d in drives)),
                float(max(d['t_max'] for d in drives)))

    def coverage(self, xy: np.ndarray, timestamps: np.ndarray) -> Dict[str, np.ndarray]:
        """Which of a drive's F frames the map can answer at all, from its extent and
        time span only (no tile is read): ``inside`` (F,) bool, the position within
        ``max_dist`` of the extent; ``after`` (F,) bool, the time after the first mapped
        keyframe (a query answers from frames recorded before its time)."""
        xy = np.asarray(xy, np.float64).reshape(-1, 2)
        ts = np.asarray(timestamps, np.float64).reshape(-1)
        ext, span = self.extent(), self.time_span()
        if ext is None or span is None:
            return dict(inside=np.zeros(len(xy), bool), after=np.zeros(len(ts), bool))
        r = float(self.rules['max_dist'])
        inside = (xy[:, 0] >= ext[0] - r) & (xy[:, 0] <= ext[2] + r) & \
            (xy[:, 1] >= ext[1] - r) & (xy[:, 1] <= ext[3] + r)
        return dict(inside=inside, after=ts > span[0])

    def _log_once(self, reason):
        if reason not in self._logged:
            self._logged.add(reason)
            print_log(f'traversal map {self.map_dir}: {reason}: zero traversals (masked); '
                      'logged once', logger='current')

    def candidates(self, xy: np.ndarray) -> List[str]:
        """Drives with a keyframe within ``max_dist`` of ``xy`` (the tiles around it)."""
        r = self.rules['max_dist']
        lo, hi = self._tile_key(xy - r), self._tile_key(xy + r)
        order = self.manifest['drive_order']
        found = set()
        for ix in range(lo[0], hi[0] + 1):
            for iy in range(lo[1], hi[1] + 1):
                name = f'{ix}_{iy}'
                if name not in self.manifest['tiles']:
                    continue
                t = self._tile(name)
                near = np.einsum('ij,ij->i', t['xy'] - xy, t['xy'] - xy) <= r * r
                found.update(np.unique(t['drive'][near]).tolist())
        return sorted(order[i] for i in found)

    def query(self, ego2global: np.ndarray, timestamp: float, n: int,
              exclude: Iterable[str] = (), points: bool = True) -> MapAnswer:
        """The first ``n`` traversals the index would choose under ``history='past'`` for
        a sample at ``ego2global`` recorded at ``timestamp``.

        Args:
            ego2global (np.ndarray): (4, 4) ego pose (or (2,) xy).
            timestamp (float): The current time (s); only frames recorded before it.
            n (int): Traversals wanted (the model's ``num_traversals``).
            exclude (Iterable[str]): Drives never used (the car's own drive).
            points (bool): Also decode the frames' points.

        Returns:
            MapAnswer: zero traversals, masked and logged once, where the pose is far
            from every mapped drive or the time is before all of them.
        """
        pose = np.asarray(ego2global, np.float64)
        xy = pose[:2, 3] if pose.shape == (4, 4) else pose.reshape(2)
        drives = self.manifest['drives']
        reason = None
        if not drives:
            reason = 'the map is empty'
        elif timestamp <= min(d['t_min'] for d in drives.values()):
            reason = 'the time is before every mapped drive'
        travs = []
        if reason is None:
            skip = set(exclude)
            rules = {k: self.rules[k] for k in ('offsets', 'max_dist', 'offset_tolerance')}
            for name in self.candidates(xy):
                if name in skip or drives[name]['t_min'] >= timestamp:
                    continue
                t = drive_traversal(self.drive(name), xy, timestamp, history='past', **rules)
                if t is not None:
                    travs.append(t)
            travs = rank_traversals(travs, self.rules['rank_by'],
                                    self.rules['max_candidates'])[:max(n, 0)]
            if not travs:
                reason = 'no mapped drive within max_dist of the pose before that time'
        if reason is not None and n > 0:
            self._log_once(reason)
        pts = [[self.frame_points(t['scene'], i) for i in t['indices']] for t in travs] \
            if points else []
        mask = np.zeros(max(n, 0), bool)
        mask[:len(travs)] = True
        return MapAnswer(traversals=travs, points=pts, mask=mask,
                         reason=reason if len(travs) < n else None)
