"""Transforms that load past traversals into the current LiDAR frame and perturb them.

Shape legend: T traversals (``num_traversals``), P_t points of traversal t.
"""
from typing import TYPE_CHECKING, List, Optional, Tuple, Union

import numpy as np
from mmcv.transforms import BaseTransform
from mmdet3d.registry import TRANSFORMS

from ...structures import as_matrix4
from ..traversals.store import FrameCache, StoreError

if TYPE_CHECKING:
    from ..traversals.map import TraversalMap

__all__ = ['LoadPastTraversals', 'PastTraversalNoise', 'MapPastTraversals', 'place_traversals']


def _sample_name(results):
    """'sample 12 (frame <token>, CAM_FRONT)' for error messages."""
    extra = [str(results[k]) for k in ('token', 'cam_name') if results.get(k) is not None]
    return f'sample {results.get("sample_idx", "?")}' + (f' ({", ".join(extra)})'
                                                         if extra else '')


def place_traversals(results: dict, frames: List[List[Tuple[np.ndarray, np.ndarray]]],
                      num_traversals: int, fill: str = 'mask') -> dict:
    """Set ``past_points`` / ``past_mask`` (and ``ori_cam2img``) from the chosen
    traversals' frames: per traversal, per frame, (points (P, 3) in that frame's LiDAR
    frame, its lidar2global (4, 4)); see :class:`LoadPastTraversals` (shared by the
    traversal-map transform of the inferencer)."""
    cur = np.asarray(results['lidar2global'], dtype=np.float64)
    global2cur = np.linalg.inv(cur)
    aug = results.get('lidar_aug_matrix')
    if aug is not None:         # a scene augmentation already ran: join its frame
        global2cur = as_matrix4(aug) @ global2cur
    points = []
    for parts in frames:
        moved = []
        for pts, past2global in parts:
            m = global2cur @ past2global
            moved.append((pts.astype(np.float64) @ m[:3, :3].T + m[:3, 3]).astype(np.float32))
        points.append(np.concatenate(moved) if moved else np.zeros((0, 3), np.float32))
    mask = [True] * len(points)
    slots = max(num_traversals, 1)
    if len(points) < slots:
        missing = slots - len(points)
        if fill == 'repeat' and points:
            points += [points[i % len(points)] for i in range(missing)]
            mask += [True] * missing
        else:
            points += [np.zeros((0, 3), np.float32) for _ in range(missing)]
            mask += [False] * missing
    results['past_points'] = points
    results['past_mask'] = np.array(mask, dtype=bool)
    if results.get('cam2img') is not None and results.get('ori_cam2img') is None:
        results['ori_cam2img'] = np.array(results['cam2img'], dtype=np.float64)
    return results


@TRANSFORMS.register_module()
class LoadPastTraversals(BaseTransform):
    """Load up to ``num_traversals`` past traversals of the sample from the traversal store.

    Each traversal's frames (one per along-road offset) are moved into the CURRENT LiDAR
    frame (``inv(lidar2global) @ past_lidar2global``) and concatenated. Where a scene
    augmentation already ran (``lidar_aug_matrix`` recorded, ``RandomSceneAug3D``), they
    are moved on into its augmented frame, so the two transforms may come in any order.

    Selection: ``select='random'`` (training) draws a random subset of the best
    ``top_k`` traversals (all when None); ``select='first'`` (testing) always takes the
    first ``num_traversals``, deterministically. With fewer than ``num_traversals``:
    ``fill='mask'`` (default) pads with empty traversals whose mask is False;
    ``fill='repeat'`` repeats the available ones cyclically (the authors' way, no mask
    information). With none: ``num_traversals`` empty traversals, all masked.
    ``num_traversals=0`` (the paper's N_max = 0 row) loads nothing and gives one empty,
    masked slot, so the detector sees its "no past" input.

    Traversal dropout (beyond the paper, training only): with ``traversal_dropout=p > 0``
    a share p of the samples loads no traversal at all (every slot masked, the input of
    a road without history) and each of the others loads a count drawn uniformly from
    1 to ``num_traversals`` (capped by what the sample has), so that one model learns
    every history from none to N. The draws come from numpy's global generator, which
    the plugin's dataset seeds per sample position: a resumed run draws the same counts.

    Required keys: ``past_traversals`` (list of dicts with ``frames``: store tokens),
    ``traversal_store``, ``lidar2global`` (4, 4).
    Added keys: ``past_points`` (list of T float32 arrays (P_t, 3), current LiDAR frame),
    ``past_mask`` (T,) bool, and ``ori_cam2img`` (a copy of ``cam2img``) when the sample
    has a ``cam2img`` but no ``ori_cam2img`` yet: put this transform before the image
    augmentations, which edit ``cam2img`` in place (AsyncDepthRenderer needs the original).

    Args:
        num_traversals (int): T, the number of traversals produced (0: one masked empty
            slot). Defaults to 5.
        select (str): 'random' or 'first'. Defaults to 'first'.
        top_k (int, optional): With 'random', draw from the best top_k only.
        fill (str): 'mask' or 'repeat'. Defaults to 'mask'.
        cache_mb (float): Memory budget of the decoded past frames kept per process
            (:class:`~..traversals.store.FrameCache`; 0: decode every time). The six
            camera samples of a frame and every later epoch read the same past frames.
            Defaults to 512.
        backend_args (dict, optional): Arguments of the storage backend the store is
            read through (:mod:`mmengine.fileio`), as mmdet3d's loaders take them, e.g.
            ``dict(backend='petrel', path_mapping=...)``. Defaults to None: inferred from
            the store path (the local disk for plain paths).
        traversal_dropout (float): Share of the samples loaded with no traversal; when
            above 0 the others load a random count from 1 to ``num_traversals``. Only
            with ``select='random'`` (training). Defaults to 0 (the paper's recipe).
    """

    def __init__(self, num_traversals: int = 5, select: str = 'first',
                 top_k: Optional[int] = None, fill: str = 'mask', cache_mb: float = 512.0,
                 backend_args: Optional[dict] = None, traversal_dropout: float = 0.0):
        if int(num_traversals) != num_traversals or num_traversals < 0:
            raise ValueError(f'num_traversals must be an integer >= 0, got {num_traversals!r}')
        num_traversals = int(num_traversals)
        if select not in ('random', 'first'):
            raise ValueError(f"select must be 'random' or 'first', got {select!r}")
        if fill not in ('mask', 'repeat'):
            raise ValueError(f"fill must be 'mask' or 'repeat', got {fill!r}")
        if top_k is not None and (int(top_k) != top_k or top_k < 1):
            raise ValueError(f'top_k must be None or an integer >= 1, got {top_k!r}')
        try:
            traversal_dropout = float(traversal_dropout)
        except (TypeError, ValueError):
            raise ValueError('traversal_dropout must be a number in [0, 1), got '
                             f'{traversal_dropout!r}') from None
        if not 0.0 <= traversal_dropout < 1.0:
            raise ValueError('traversal_dropout must be in [0, 1) (the share of samples '
                             f'without traversals), got {traversal_dropout!r}')
        if traversal_dropout > 0 and select != 'random':
            raise ValueError("traversal_dropout is a training augmentation: it needs "
                             f"select='random', got select={select!r} (test pipelines set "
                             'the count with num_traversals)')
        self.num_traversals, self.select, self.top_k, self.fill = (num_traversals, select,
                                                                   top_k, fill)
        self.traversal_dropout = traversal_dropout
        self.backend_args = backend_args
        self.cache = FrameCache(cache_mb, backend_args=backend_args)

    def _choose(self, travs):
        if self.select == 'first':
            return list(travs[:self.num_traversals])
        pool = list(travs[:self.top_k]) if self.top_k else list(travs)
        k = self.num_traversals
        if self.traversal_dropout > 0 and k > 0:
            k = 0 if np.random.random() < self.traversal_dropout else \
                int(np.random.randint(1, k + 1))
        k = min(k, len(pool))
        idx = np.random.permutation(len(pool))[:k]
        return [pool[i] for i in idx]

    def transform(self, results: dict) -> dict:
        store = results['traversal_store']
        chosen = self._choose(results.get('past_traversals', []))
        frames = []
        for trav in chosen:
            parts = []
            for tok in trav['frames']:
                try:
                    parts.append(self.cache.read(store, tok))
                except StoreError as e:
                    raise StoreError(f'{_sample_name(results)}, past traversal of scene '
                                     f'{trav.get("scene", "?")}: {e}') from e
            frames.append(parts)
        return place_traversals(results, frames, self.num_traversals, self.fill)

    def __repr__(self):
        return (f'{self.__class__.__name__}(num_traversals={self.num_traversals}, '
                f'select={self.select!r}, top_k={self.top_k}, fill={self.fill!r}, '
                f'traversal_dropout={self.traversal_dropout:g}, '
                f'cache_mb={self.cache.max_bytes / 2**20:g}, '
                f'backend_args={self.backend_args})')


@TRANSFORMS.register_module()
class PastTraversalNoise(BaseTransform):
    """Simulated localisation error of the past traversals (the paper's robustness study).

    One draw per sample, applied to every past point (current LiDAR frame): a translation
    along a random unit vector with length ~ N(0, sigma_t) and a yaw about the LiDAR z axis
    ~ N(0, sigma_r degrees). Usable at test time and as training augmentation; with both
    sigmas 0 it is the identity (the SynthTown pipelines keep it in place so that the
    ``past_noise`` shorthand only sets its values).

    Required / modified keys: ``past_points`` (list of (P_t, 3) arrays; replaced, not
    written into). Added key: ``past_noise`` dict(translation (3,), yaw (rad)).

    Args:
        sigma_t (float): Translation std in metres. Defaults to 0.
        sigma_r (float): Yaw std in degrees. Defaults to 0.
        seed (int, optional): With a seed, the draw of a sample depends only on
            (seed, sample_idx): the same noise every epoch and in any worker order.
    """

    def __init__(self, sigma_t: float = 0.0, sigma_r: float = 0.0, seed: Optional[int] = None):
        if sigma_t < 0 or sigma_r < 0:
            raise ValueError(f'sigmas must be >= 0, got sigma_t={sigma_t}, sigma_r={sigma_r}')
        if seed is not None and (isinstance(seed, bool) or int(seed) != seed or seed < 0):
            raise ValueError(f'PastTraversalNoise seed must be None or an integer >= 0, got '
                             f'{seed!r} (the knobs past_noise.seed / train_past_noise.seed, '
                             'e.g. --cfg-options past_noise.seed=0)')
        self.sigma_t, self.sigma_r, self.seed = float(sigma_t), float(sigma_r), seed

    def transform(self, results: dict) -> dict:
        if self.sigma_t == 0 and self.sigma_r == 0:
            results['past_noise'] = dict(translation=np.zeros(3), yaw=0.0)
            return results
        if self.seed is None:
            rng = np.random.default_rng(np.random.randint(2**31))
        else:
            rng = np.random.default_rng([self.seed, int(results.get('sample_idx', 0))])
        direction = rng.normal(size=3)
        direction /= max(np.linalg.norm(direction), 1e-12)
        t = direction * rng.normal(0.0, self.sigma_t) if self.sigma_t else np.zeros(3)
        yaw = np.deg2rad(rng.normal(0.0, self.sigma_r)) if self.sigma_r else 0.0
        c, s = np.cos(yaw), np.sin(yaw)
        rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        results['past_points'] = [(p.astype(np.float64) @ rot.T + t).astype(np.float32)
                                  for p in results['past_points']]
        results['past_noise'] = dict(translation=t, yaw=float(yaw))
        return results

    def __repr__(self):
        return (f'{self.__class__.__name__}(sigma_t={self.sigma_t}, sigma_r={self.sigma_r}, '
                f'seed={self.seed})')


@TRANSFORMS.register_module()
class MapPastTraversals(BaseTransform):
    """LoadPastTraversals for a car on the road: the traversals come from a traversal map
    (:class:`~..traversals.map.TraversalMap`) queried by the sample's ego pose and time,
    as the offline index would choose them under ``history='past'``; the points are
    placed as LoadPastTraversals places them (:func:`place_traversals`).

    Required keys: ``ego2global`` (4, 4), ``lidar2global`` (4, 4), ``timestamp`` (s);
    ``scene`` (optional: that drive is never used, as the index never uses a sample's
    own drive). Added keys: those of LoadPastTraversals, ``past_traversals`` (what the
    map chose) and ``map_query_s`` (the query's wall time).

    Args:
        map_dir (str or TraversalMap): The map (a local path or a URI of any
            :mod:`mmengine.fileio` backend), or the map opened already.
        num_traversals (int): T. Defaults to 5.
        fill (str): 'mask' or 'repeat'. Defaults to 'mask'.
        backend_args (dict, optional): Arguments of the storage backend the map is read
            through, as mmdet3d's loaders take them. Defaults to None: inferred from the
            path. Not used when ``map_dir`` is a TraversalMap (it has its own).
    """

    def __init__(self, map_dir: Union[str, 'TraversalMap'], num_traversals: int = 5,
                 fill: str = 'mask', backend_args: Optional[dict] = None):
        from ..traversals.map import TraversalMap
        if fill not in ('mask', 'repeat'):
            raise ValueError(f"fill must be 'mask' or 'repeat', got {fill!r}")
        self.map = map_dir if isinstance(map_dir, TraversalMap) else \
            TraversalMap(map_dir, backend_args=backend_args)
        self.num_traversals, self.fill = int(num_traversals), fill
        self._last = None

    def transform(self, results: dict) -> dict:
        import time
        pose = np.asarray(results['ego2global'], dtype=np.float64)
        scene = results.get('scene')
        key = (float(results['timestamp']), pose.tobytes(), scene)
        start = time.perf_counter()
        if self._last is None or self._last[0] != key:      # the cameras of one frame
            ans = self.map.query(pose, float(results['timestamp']), self.num_traversals,
                                 exclude=[scene] if scene else ())
            self._last = (key, ans)
        ans = self._last[1]
        results['map_query_s'] = time.perf_counter() - start
        results['past_traversals'] = [{k: v for k, v in t.items() if k != 'indices'}
                                      for t in ans.traversals]
        return place_traversals(results, ans.points, self.num_traversals, self.fill)

    def __repr__(self):
        return (f'{self.__class__.__name__}(map_dir={self.map.map_dir!r}, '
                f'num_traversals={self.num_traversals}, fill={self.fill!r}, '
                f'backend_args={self.map.backend_args})')
