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
  its own localisation is accurate; inaccurate frames never serve as history either.

Shapes: F frames of one scene.
"""
from collections import Counter, defaultdict
from dataclasses import dataclass
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

import numpy as np
from scipy.spatial import cKDTree

__all__ = ['TraversalFrame', 'build_traversal_index']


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
    """
    token: str
    scene: str
    order: int
    xy: np.ndarray
    split: str
    location: Optional[str] = None
    hgt_stdev: float = 0.0
    accurate: bool = True


def _offset_frames(scene_frames, dists, closest, offsets, tol):
    """Tokens of the frames at the offsets from frame ``closest``, or None."""
    out = []
    for off in offsets:
        if off == 0:
            out.append(scene_frames[closest].token)
            continue
        side = np.arange(closest) if off < 0 else np.arange(closest + 1, len(scene_frames))
        if len(side) == 0:
            return None
        err = np.abs(dists[closest, side] - abs(off))
        j = int(side[np.argmin(err)])
        if err.min() > tol:
            return None
        out.append(scene_frames[j].token)
    return out


def build_traversal_index(frames: Sequence[TraversalFrame], offsets: Sequence[float],
                          max_dist: float = 3.0, offset_tolerance: float = 3.0,
                          max_candidates: Optional[int] = None, min_traversals: int = 2,
                          history_splits: Optional[Dict[str, Sequence[str]]] = None,
                          location_based: bool = False, rank_by: str = 'distance',
                          excluded_history_scenes: Iterable[str] = ()
                          ) -> Tuple[Dict[str, List[dict]], Counter]:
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

    Returns:
        tuple[dict, Counter]: token -> list of traversals (``scene``, ``frames`` (one token
        per offset), ``distance``, ``hgt_stdev``), best first; and the number of samples
        dropped per reason (``no traversal``, ``too few traversals``, ``inaccurate
        localisation``).
    """
    if rank_by not in ('distance', 'hgt_stdev'):
        raise ValueError(f"rank_by must be 'distance' or 'hgt_stdev', got {rank_by!r}")
    by_scene = defaultdict(list)
    for f in frames:
        by_scene[f.scene].append(f)
    scenes = {}
    for name, fs in by_scene.items():
        fs.sort(key=lambda f: f.order)
        xy = np.stack([f.xy for f in fs])
        scenes[name] = dict(frames=fs, xy=xy, tree=cKDTree(xy), split=fs[0].split,
                            dists=np.linalg.norm(xy[:, None] - xy[None], axis=-1),
                            pos={f.token: i for i, f in enumerate(fs)})
        if len({f.split for f in fs}) != 1:
            raise ValueError(f'scene {name!r} has frames in several splits')
    excluded = set(excluded_history_scenes)
    at_location = defaultdict(list)
    if location_based:
        for f in frames:
            if f.location:
                at_location[f.location].append(f)

    index, dropped = {}, Counter()
    for name, sc in scenes.items():
        allowed = set((history_splits or {}).get(sc['split'], [sc['split']]))
        others = [o for o in scenes if o != name and o not in excluded
                  and scenes[o]['split'] in allowed]
        # closest frame of every other scene for all frames of this scene at once
        closest = {}
        if not location_based:
            for o in others:
                d, j = scenes[o]['tree'].query(sc['xy'])
                closest[o] = (d, j)
        for i, f in enumerate(sc['frames']):
            if not f.accurate:
                dropped['inaccurate localisation'] += 1
                continue
            cands = []
            if location_based:
                for g in at_location.get(f.location, []):
                    if g.scene == name or g.scene not in others or not g.accurate:
                        continue
                    o = scenes[g.scene]
                    j = o['pos'][g.token]
                    cands.append((g.scene, float(np.linalg.norm(o['xy'][j] - f.xy)), j))
            else:
                for o in others:
                    d, j = closest[o]
                    if scenes[o]['frames'][j[i]].accurate:
                        cands.append((o, float(d[i]), int(j[i])))
            trav = []
            for o, dist, j in cands:
                if dist > max_dist:
                    continue
                toks = _offset_frames(scenes[o]['frames'], scenes[o]['dists'], j, offsets,
                                      offset_tolerance)
                if toks is not None:
                    trav.append(dict(scene=o, frames=toks, distance=dist,
                                     hgt_stdev=float(scenes[o]['frames'][j].hgt_stdev)))
            key = (lambda t: (t['distance'], t['scene'])) if rank_by == 'distance' else \
                (lambda t: (t['hgt_stdev'], t['scene']))
            trav.sort(key=key)
            if max_candidates is not None:
                trav = trav[:max_candidates]
            if len(trav) < min_traversals:
                dropped['no traversal' if not trav else 'too few traversals'] += 1
            else:
                index[f.token] = trav             # with min_traversals 0, maybe empty
    return index, dropped
