"""Are the far cars without a LiDAR point visible to the camera?

From the world itself (seed SEED, Ithaca365 layout), on the held-out (latest) drive of
each route, every STRIDE-th keyframe: for each annotated car in front of the camera (its
centre projects into the image, 0-60 m from the ego), the LiDAR rays that hit it (the
sweep's own ray cast, before dropout), the points the recorded sweep counts in its box,
and the camera pixels that see it.

Example::

    python -m projects.synthtown_study.synthtown_study.analysis.hidden_cars 1 10
"""
import argparse
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
from tqdm import tqdm

from asyncdepth_plugin.synthetic import SynthTown, get_preset
from asyncdepth_plugin.synthetic.sensors import CameraSpec, lidar_rays, pixel_rays, scan_lidar
from asyncdepth_plugin.synthetic.simulate import count_points_in_boxes
from asyncdepth_plugin.synthetic.world import Traversal

__all__ = ['FIELDS', 'car_sightings', 'summarize_sightings', 'format_summary', 'main']

#: The columns of a sighting: ego distance (m), LiDAR rays hitting the car, recorded
#: points in its box, camera pixels seeing it, whether it is parked (0 / 1).
FIELDS = ('dist', 'lidar_rays', 'points', 'pixels', 'parked')
BINS = ((0.0, 30.0), (30.0, 50.0), (50.0, 60.0))


def _objects_hit(scene, origin: np.ndarray, dirs: np.ndarray,
                 max_dist: Optional[float] = None) -> np.ndarray:
    """The object index of what each ray hits first (rays that hit nothing left out)."""
    kw = {} if max_dist is None else dict(max_dist=max_dist)
    hit = scene.cast(np.broadcast_to(origin, dirs.shape).copy(), dirs, **kw)
    return hit['obj'][hit['hit']]


def _frame_sightings(world: SynthTown, trav: Traversal, k: int, cam: CameraSpec,
                     max_dist: float) -> List[Tuple[float, int, int, int, int]]:
    times, ss = world.frame_times(trav)
    t, e2g = times[k], world.ego2global(trav, ss[k])
    scene, lidar = world.ray_scene(trav, t), world.rig.lidar
    l2g = e2g @ lidar.lidar2ego
    lidar_obj = _objects_hit(scene, l2g[:3, 3], lidar_rays(lidar) @ l2g[:3, :3].T,
                             max_dist=lidar.max_range)
    pts = scan_lidar(scene, l2g, lidar, np.random.default_rng([trav.seed, k]))
    pts_global = pts[:, :3].astype(np.float64) @ l2g[:3, :3].T + l2g[:3, 3]
    c2g = e2g @ cam.cam2ego
    cam_obj = _objects_hit(scene, c2g[:3, 3], pixel_rays(cam.K, cam.hw)[0] @ c2g[:3, :3].T)
    agents = world.agents_at(trav, t)
    npts = count_points_in_boxes(pts_global, [
        dict(bottom=base, size=np.asarray(a.size, float), rotation=rot)
        for a, base, _, rot in agents])
    g2c = np.linalg.inv(c2g)
    rows = []
    for i, (a, base, _, _) in enumerate(agents):
        if a.cls != 'car':
            continue
        dist = float(np.hypot(*(base[:2] - e2g[:2, 3])))
        centre = g2c[:3, :3] @ (base + [0.0, 0.0, a.size[2] / 2]) + g2c[:3, 3]
        if dist > max_dist or centre[2] <= 0.5:
            continue
        u, v = (np.asarray(cam.K) @ centre)[:2] / centre[2]
        if not (0 <= u < cam.hw[1] and 0 <= v < cam.hw[0]):
            continue
        rows.append((dist, int((lidar_obj == i).sum()), npts[i], int((cam_obj == i).sum()),
                     int(a.static)))
    return rows


def car_sightings(world: SynthTown, stride: int = 1, camera: str = 'cam0',
                  max_dist: float = 60.0, drives: Optional[Sequence[Traversal]] = None,
                  progress: bool = False) -> Dict[str, np.ndarray]:
    """Every sighting of an annotated car in front of one camera.

    Args:
        world (SynthTown): The world.
        stride (int): Every ``stride``-th keyframe of each drive.
        camera (str): Name of the camera of the rig.
        max_dist (float): Cars farther from the ego (xy, m) are left out.
        drives (Sequence[Traversal], optional): Drives to look at; defaults to the
            held-out (latest) drive of each route.
        progress (bool): Show a progress bar per drive.

    Returns:
        dict: one (N,) array per entry of :data:`FIELDS`, a car in a keyframe each.

    Raises:
        ValueError: for a camera the rig lacks or a stride below 1.
    """
    cams = {c.name: c for c in world.rig.cameras}
    if camera not in cams:
        raise ValueError(f'no camera {camera!r} in the rig; it has {sorted(cams)}')
    if stride < 1:
        raise ValueError(f'stride must be >= 1, got {stride}')
    if drives is None:
        drives = [t for t in world.traversals if t.k == world.preset.traversals - 1]
    rows = []
    for trav in drives:
        num = len(world.frame_times(trav)[0])
        for k in tqdm(range(0, num, stride), desc=f'drive {trav.index}', disable=not progress,
                      leave=False):
            rows += _frame_sightings(world, trav, k, cams[camera], max_dist)
    table = np.array(rows, dtype=np.float64).reshape(-1, len(FIELDS))
    return {name: table[:, i] for i, name in enumerate(FIELDS)}


def _share(x: np.ndarray, empty: float) -> float:
    return float(np.mean(x)) if len(x) else empty


def summarize_sightings(sightings: Dict[str, np.ndarray],
                        bins: Sequence[Tuple[float, float]] = BINS) -> List[dict]:
    """Per distance bin [lo, hi): ``cars``; ``zero_points``, the share of them with no
    recorded point; of those, the shares hit by a LiDAR ray (``lidar_hit``), seen by at
    least 1 and 10 pixels (``pixels_1``, ``pixels_10``) and parked (``parked``), 0 when
    there is none; and ``with_points_pixels_10``, the share of the cars with points seen by
    at least 10 pixels (NaN when there is none)."""
    out = []
    for lo, hi in bins:
        s = (sightings['dist'] >= lo) & (sightings['dist'] < hi)
        z = s & (sightings['points'] == 0)
        out.append(dict(
            lo=lo, hi=hi, cars=int(s.sum()), zero_points=float(z.sum() / max(s.sum(), 1)),
            lidar_hit=_share(sightings['lidar_rays'][z] > 0, 0.0),
            pixels_1=_share(sightings['pixels'][z] >= 1, 0.0),
            pixels_10=_share(sightings['pixels'][z] >= 10, 0.0),
            parked=_share(sightings['parked'][z], 0.0),
            with_points_pixels_10=_share(sightings['pixels'][s & (sightings['points'] > 0)]
                                         >= 10, float('nan'))))
    return out


def format_summary(summary: Sequence[dict], camera: str = 'cam0') -> List[str]:
    """The printed lines: one per distance bin."""
    return [f"{b['lo']:g}-{b['hi']:g} m: {b['cars']} cars; recorded 0 points "
            f"{b['zero_points']:.1%}; of those: LiDAR rays hitting them {b['lidar_hit']:.1%}, "
            f"seen by >= 1 / >= 10 {camera} pixels {b['pixels_1']:.1%} / "
            f"{b['pixels_10']:.1%}, parked {b['parked']:.1%}; cars with points: >= 10 "
            f"pixels {b['with_points_pixels_10']:.1%}" for b in summary]


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('seed', type=int, help='world seed')
    parser.add_argument('stride', type=int, help='every STRIDE-th keyframe of each drive')
    parser.add_argument('--preset', default='study', help='SynthTown preset (default study)')
    parser.add_argument('--camera', default='cam0', help='camera of the rig (default cam0)')
    args = parser.parse_args(argv)
    world = SynthTown(args.seed, get_preset(args.preset), 'ithaca365')
    sightings = car_sightings(world, args.stride, camera=args.camera, progress=True)
    print(f"{len(sightings['dist'])} car sightings ({args.camera}, 0-60 m)")
    print('\n'.join(format_summary(summarize_sightings(sightings), args.camera)))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
