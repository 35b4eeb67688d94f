"""The past-traversal index: which earlier drives of the same place each sample may use.

One module owns the selection for both datasets (the paper, section 3, and the authors'
settings):

- a *traversal* is another scene (drive) whose closest keyframe lies within ``max_dist``
  (3 m, xy) of the sample's ego position; with ``location_based`` (Ithaca365) the
  candidates are the scenes having a frame at the sample's ``location`` token instead;
- candidates come only from the splits allowed by ``history_splits`` (Lyft: the same split;
  Ithaca365: train history for train samples, any for test samples) and never from the
  sample's own scene; they are ranked by the closest distance (Lyft) or by the height
  standard deviation of their localisation (Ithaca365), and at most ``max_candidates``
  are kept;
- per traversal, one frame per along-road offset (metres; negative: earlier in that
  drive's own time order, positive: later), the frame whose xy distance from the closest
  frame is nearest to |offset|, within ``offset_tolerance``; a traversal missing any
  offset is not used;
- a sample is indexed only with at least ``min_traversals`` valid traversals, and only if
  its own localisation is accurate; inaccurate frames never serve as history either;
- ``history``: 'any' (the paper's protocol and the authors' code, the default: a
  traversal may be a drive recorded after the sample) or 'past' (only frames recorded
  strictly before the sample's timestamp: each chosen frame, closest and offsets, is
  checked, so a drive that overtakes the sample's time offers only its earlier frames).
  'past' is what a deployed car has.

:func:`drive_traversal` and :func:`rank_traversals` are the rules for one candidate
drive and for the ranking; the traversal map (:mod:`.map`) answers pose queries with them.

Shapes: F frames of one scene.
"""
from collections import Counter, defaultdict
from dataclasses import dataclass
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

import numpy as np
from scipy.spatial import cKDTree

__all__ = ['TraversalFrame', 'DriveTable', 'HISTORIES', 'build_traversal_index',
           'drive_traversal', 'rank_traversals', 'later_than_sample']


@dataclass
class TraversalFrame:
    """A keyframe as the index sees it.

    Args:
        token (str): Frame token (the LiDAR sample_data token is used by the store).
        scene (str): Scene (drive) name.
        order (int): Position in the scene's time order.
        xy (np.ndarray): (2,) ego position, global frame.
        split (str): Split of the scene.
        location (str, optional): Place token (Ithaca365).
        hgt_stdev (float): Localisation height std (Ithaca365 ranking). Defaults to 0.
        accurate (bool): Localisation accurate enough to serve as history.
        timestamp (float, optional): Recording time in seconds (``history='past'``).
    """
    token: str
    scene: str
    order: int
    xy: np.ndarray
    split: str
    location: Optional[str] = None
    hgt_stdev: float = 0.0
    accurate: bool = True
    timestamp: Optional[float] = None


HISTORIES = ('any', 'past')


class DriveTable:
    """The keyframes of one drive as arrays, in the drive's time order: what the selection
    rules read (shared by :func:`build_traversal_index` and the traversal map).

    Args:
        name (str): Scene (drive) name.
        tokens (Sequence[str]): (F,) frame tokens.
        xy (np.ndarray): (F, 2) ego positions, global frame.
        timestamps (np.ndarray, optional): (F,) recording times in seconds (needed by
            ``history='past'``).
        accurate (np.ndarray, optional): (F,) localisation accurate enough to serve as
            history. Defaults to all True.
        hgt_stdev (np.ndarray, optional): (F,) localisation height std. Defaults to 0.
    """

    def __init__(self, name: str, tokens: Sequence[str], xy: np.ndarray,
                 timestamps: Optional[np.ndarray] = None, accurate: Optional[np.ndarray] = None,
                 hgt_stdev: Optional[np.ndarray] = None):
        self.name = name
        self.tokens = list(tokens)
        self.xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        n = len(self.tokens)
        self.timestamps = None if timestamps is None else np.asarray(timestamps, np.float64)
        self.accurate = np.ones(n, bool) if accurate is None else np.asarray(accurate, bool)
        self.hgt_stdev = np.zeros(n) if hgt_stdev is None else np.asarray(hgt_stdev, float)

    def usable(self, query_t: Optional[float], history: str) -> np.ndarray:
        """(F,) frames that may serve as history of a sample recorded at ``query_t``:
        every frame under 'any', those recorded strictly before it under 'past'."""
        if history == 'any':
            return np.ones(len(self.tokens), bool)
        if self.timestamps is None or query_t is None or not np.isfinite(query_t):
            raise ValueError(f"history='past' needs timestamps: drive {self.name!r} or its "
                             f'query has none')
        return self.timestamps < query_t


def drive_traversal(drive: DriveTable, query_xy: np.ndarray, query_t: Optional[float],
                    offsets: Sequence[float], max_dist: float = 3.0,
                    offset_tolerance: float = 3.0, history: str = 'any',
                    closest: Optional[int] = None) -> Optional[dict]:
    """The traversal that ``drive`` offers a sample at ``query_xy`` recorded at
    ``query_t``, or None: the rules of the module docstring for one candidate drive.

    Args:
        drive (DriveTable): The candidate drive.
        query_xy (np.ndarray): (2,) the sample's ego position.
        query_t (float, optional): The sample's time (s); read under 'past' only.
        offsets (Sequence[float]): Along-road offsets (m).
        max_dist (float): Closest-frame distance limit (m).
        offset_tolerance (float): Largest |distance - |offset|| accepted (m).
        history (str): 'any' or 'past' (only frames recorded before ``query_t``, each
            chosen frame checked).
        closest (int, optional): The frame taken as the closest one (Ithaca365: the
            frame at the sample's location); default: the nearest usable frame.

    Returns:
        dict, optional: ``scene``, ``frames`` (tokens, one per offset), ``indices``,
        ``timestamps`` (None without timestamps), ``distance``, ``hgt_stdev``.
    """
    usable = drive.usable(query_t, history)
    query_xy = np.asarray(query_xy, dtype=np.float64)
    if closest is None:
        cand = np.flatnonzero(usable)
        if cand.size == 0:
            return None
        d = np.linalg.norm(drive.xy[cand] - query_xy, axis=1)
        k = int(np.argmin(d))
        j, dist = int(cand[k]), float(d[k])
    else:
        j = int(closest)
        if not usable[j]:
            return None
        dist = float(np.linalg.norm(drive.xy[j] - query_xy))
    if dist > max_dist or not drive.accurate[j]:
        return None
    out = []
    for off in offsets:
        if off == 0:
            out.append(j)
            continue
        side = np.flatnonzero(usable[:j]) if off < 0 else j + 1 + np.flatnonzero(usable[j + 1:])
        if len(side) == 0:
            return None
        err = np.abs(np.linalg.norm(drive.xy[side] - drive.xy[j], axis=1) - abs(off))
        k = int(np.argmin(err))
        if err[k] > offset_tolerance:
            return None
        out.append(int(side[k]))
    ts = None if drive.timestamps is None else [float(drive.timestamps[i]) for i in out]
    return dict(scene=drive.name, frames=[drive.tokens[i] for i in out], indices=out,
                timestamps=ts, distance=dist, hgt_stdev=float(drive.hgt_stdev[j]))


def rank_traversals(travs: List[dict], rank_by: str = 'distance',
                    max_candidates: Optional[int] = None) -> List[dict]:
    """Best first: by closest distance or by height std (ties by scene name); at most
    ``max_candidates``."""
    if rank_by not in ('distance', 'hgt_stdev'):
        raise ValueError(f"rank_by must be 'distance' or 'hgt_stdev', got {rank_by!r}")
    key = (lambda t: (t['distance'], t['scene'])) if rank_by == 'distance' else \
        (lambda t: (t['hgt_stdev'], t['scene']))
    travs = sorted(travs, key=key)
    return travs if max_candidates is None else travs[:max_candidates]


def build_traversal_index(frames: Sequence[TraversalFrame], offsets: Sequence[float],
                          max_dist: float = 3.0, offset_tolerance: float = 3.0,
                          max_candidates: Optional[int] = None, min_traversals: int = 2,
                          history_splits: Optional[Dict[str, Sequence[str]]] = None,
                          location_based: bool = False, rank_by: str = 'distance',
                          excluded_history_scenes: Iterable[str] = (),
                          history: str = 'any') -> Tuple[Dict[str, List[dict]], Counter]:
    """Select the past traversals of every frame.

    Args:
        frames (Sequence[TraversalFrame]): All keyframes of all scenes and splits.
        offsets (Sequence[float]): Along-road offsets in metres (Lyft {0, -20, 20};
            Ithaca365 {0, 10, 20}).
        max_dist (float): Closest-frame distance limit (m). Defaults to 3.
        offset_tolerance (float): Largest |distance - |offset|| accepted (m).
        max_candidates (int, optional): Keep at most this many traversals per sample.
        min_traversals (int): Samples with fewer valid traversals are not indexed (0: every
            accurate frame is, with an empty list where it has no traversal).
        history_splits (dict[str, Sequence[str]], optional): For a sample's split, the
            splits its history may come from. Defaults to the same split only.
        location_based (bool): Candidates by shared ``location`` token (Ithaca365).
        rank_by (str): 'distance' (closest first) or 'hgt_stdev' (smallest first).
        excluded_history_scenes (Iterable[str]): Scenes never used as history.
        history (str): 'any' (default, the paper's protocol) or 'past' (frames recorded
            strictly before the sample only; every frame needs a ``timestamp``).

    Returns:
        tuple[dict, Counter]: token -> list of traversals (``scene``, ``frames`` (one token
        per offset), ``timestamps`` (per frame), ``distance``, ``hgt_stdev``), best first;
        and the number of samples dropped per reason (``no traversal``, ``too few
        traversals``, ``inaccurate localisation``).
    """
    if rank_by not in ('distance', 'hgt_stdev'):
        raise ValueError(f"rank_by must be 'distance' or 'hgt_stdev', got {rank_by!r}")
    if history not in HISTORIES:
        raise ValueError(f"history must be one of {HISTORIES}, got {history!r}")
    if history == 'past':
        missing = [f.token for f in frames if f.timestamp is None]
        if missing:
            raise ValueError(f"history='past' needs every frame's timestamp; {len(missing)} "
                             f'frames have none (first: {missing[0]})')
    by_scene = defaultdict(list)
    for f in frames:
        by_scene[f.scene].append(f)
    scenes = {}
    for name, fs in by_scene.items():
        fs.sort(key=lambda f: f.order)
        if len({f.split for f in fs}) != 1:
            raise ValueError(f'scene {name!r} has frames in several splits')
        ts = None if any(f.timestamp is None for f in fs) else [f.timestamp for f in fs]
        table = DriveTable(name, [f.token for f in fs], np.stack([f.xy for f in fs]), ts,
                           [f.accurate for f in fs], [f.hgt_stdev for f in fs])
        scenes[name] = dict(frames=fs, table=table, tree=cKDTree(table.xy), split=fs[0].split,
                            pos={f.token: i for i, f in enumerate(fs)})
    excluded = set(excluded_history_scenes)
    at_location = defaultdict(list)
    if location_based:
        for f in frames:
            if f.location:
                at_location[f.location].append(f)
    rules = dict(offsets=offsets, max_dist=max_dist, offset_tolerance=offset_tolerance,
                 history=history)

    index, dropped = {}, Counter()
    for name, sc in scenes.items():
        allowed = set((history_splits or {}).get(sc['split'], [sc['split']]))
        others = [o for o in scenes if o != name and o not in excluded
                  and scenes[o]['split'] in allowed]
        # distance to the nearest frame of every other scene, all frames at once: a drive
        # farther than max_dist offers nothing (its usable frames are a subset)
        nearest = {} if location_based else \
            {o: scenes[o]['tree'].query(sc['table'].xy)[0] for o in others}
        for i, f in enumerate(sc['frames']):
            if not f.accurate:
                dropped['inaccurate localisation'] += 1
                continue
            trav = []
            if location_based:
                for g in at_location.get(f.location, []):
                    if g.scene == name or g.scene not in others:
                        continue
                    o = scenes[g.scene]
                    t = drive_traversal(o['table'], f.xy, f.timestamp,
                                        closest=o['pos'][g.token], **rules)
                    if t is not None:
                        trav.append(t)
            else:
                for o in others:
                    if nearest[o][i] <= max_dist:
                        t = drive_traversal(scenes[o]['table'], f.xy, f.timestamp, **rules)
                        if t is not None:
                            trav.append(t)
            for t in trav:
                del t['indices']
            trav = rank_traversals(trav, rank_by, max_candidates)
            if len(trav) < min_traversals:
                dropped['no traversal' if not trav else 'too few traversals'] += 1
            else:
                index[f.token] = trav             # with min_traversals 0, maybe empty
    return index, dropped


def later_than_sample(traversals: Sequence[dict], timestamp: Optional[float]) -> bool:
    """Whether any chosen frame of ``traversals`` was recorded after ``timestamp``."""
    if timestamp is None:
        return False
    return any(ts is not None and ts > timestamp
               for t in traversals for ts in (t.get('timestamps') or ()))
