"""Hilly terrain and the roads laid over it.

Frames: global (x east, y north, z up, metres). A route is parameterised by arclength ``s``
along its centreline and a lateral offset ``l`` (positive to the left of the driving
direction). The road surface is ``z = road_z(s) + crossfall * l``: hills and dips along the
road (grades of several percent) and a constant crossfall across it, so the image row of a
point does not give its depth.

Shapes: M centreline samples, K query points.
"""
from dataclasses import dataclass
from typing import Sequence, Tuple

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial import cKDTree

__all__ = ['Terrain', 'Route', 'make_route', 'ROAD_HALF_WIDTH', 'SIDEWALK_OUTER',
           'KERB_HEIGHT']

ROAD_HALF_WIDTH = 5.0   # two 3.5 m lanes plus parking strips, to the kerb
SIDEWALK_OUTER = 7.5    # sidewalks from the kerb to 7.5 m from the centreline
KERB_HEIGHT = 0.15


class Terrain:
    """Natural ground: a sum of long plane waves (hills of 50-250 m half-wavelength).

    Args:
        rng (np.random.Generator): Source of the wave parameters.
        max_grade (float): Upper bound of the slope contributed by each wave.
    """

    def __init__(self, rng: np.random.Generator, max_grade: float = 0.05) -> None:
        n = 4
        self.wavelength = rng.uniform(120.0, 500.0, n)
        self.direction = rng.uniform(0, np.pi, n)
        grade = rng.uniform(0.4, 1.0, n) * max_grade
        self.amplitude = grade * self.wavelength / (2 * np.pi)
        self.phase = rng.uniform(0, 2 * np.pi, n)

    def height(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        """(K,) terrain height at (K,) x and y."""
        x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
        z = np.zeros(np.broadcast(x, y).shape)
        for a, lam, th, ph in zip(self.amplitude, self.wavelength, self.direction, self.phase):
            z += a * np.sin(2 * np.pi * (x * np.cos(th) + y * np.sin(th)) / lam + ph)
        return z


@dataclass
class Route:
    """A road: a smooth centreline sampled every ``ds`` metres, with its height profile.

    Attributes:
        name (str): Route name.
        region (str): 'north' or 'south' of the region cut.
        xy (np.ndarray): (M, 2) centreline.
        s (np.ndarray): (M,) arclength.
        heading (np.ndarray): (M,) direction of travel (radians from +x, counter-clockwise).
        road_z (np.ndarray): (M,) centreline height.
        crossfall (float): lateral slope of the road surface (dz/dl).
    """
    name: str
    region: str
    xy: np.ndarray
    s: np.ndarray
    heading: np.ndarray
    road_z: np.ndarray
    crossfall: float

    @property
    def length(self) -> float:
        return float(self.s[-1])

    def _interp(self, s):
        s = np.clip(np.asarray(s, dtype=np.float64), 0, self.length)
        x = np.interp(s, self.s, self.xy[:, 0])
        y = np.interp(s, self.s, self.xy[:, 1])
        h = np.interp(s, self.s, np.unwrap(self.heading))
        z = np.interp(s, self.s, self.road_z)
        return x, y, h, z

    def point(self, s: ArrayLike, lateral: ArrayLike = 0.0
              ) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Global (x, y, z) of the road surface at arclength s, lateral offset l.

        Returns:
            tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]: x, y, z and heading.
        """
        x, y, h, z = self._interp(s)
        lateral = np.asarray(lateral, dtype=np.float64)
        x = x - np.sin(h) * lateral
        y = y + np.cos(h) * lateral
        return x, y, z + self.crossfall * lateral, h

    def grade(self, s: ArrayLike) -> np.ndarray:
        """dz/ds of the centreline at s."""
        return np.interp(np.asarray(s, dtype=np.float64), self.s, np.gradient(self.road_z,
                                                                               self.s))


def make_route(name: str, region: str, start_xy: Tuple[float, float], start_heading: float,
               length: float, terrain: Terrain, rng: np.random.Generator, ds: float = 0.5,
               max_curvature: float = 1 / 90.0) -> Route:
    """A route with smoothly varying curvature, whose profile follows the terrain, smoothed.

    Args:
        name (str): Route name.
        region (str): Region label.
        start_xy (tuple[float, float]): First centreline point.
        start_heading (float): Initial heading in radians.
        length (float): Length in metres.
        terrain (Terrain): Ground the road is laid on.
        rng (np.random.Generator): Source of the curvature profile.
        ds (float): Sampling step.
        max_curvature (float): Largest |curvature| in 1/m.

    Returns:
        Route: The route.
    """
    s = np.arange(0.0, length + ds / 2, ds)
    kappa = np.zeros_like(s)
    for _ in range(3):
        lam = rng.uniform(60.0, 240.0)
        kappa += rng.uniform(-1, 1) * np.sin(2 * np.pi * s / lam + rng.uniform(0, 2 * np.pi))
    kappa *= max_curvature / max(1.0, np.abs(kappa).max())
    heading = start_heading + np.concatenate([[0.0], np.cumsum(kappa[:-1] * ds)])
    xy = np.cumsum(np.stack([np.cos(heading), np.sin(heading)], 1) * ds, axis=0)
    xy = xy - xy[0] + np.asarray(start_xy, dtype=np.float64)
    z = terrain.height(xy[:, 0], xy[:, 1])
    # roads smooth the terrain: a 20 m moving average keeps hills, removes bumps
    k = max(1, int(round(20.0 / ds)))
    pad = np.pad(z, (k, k), mode='edge')
    z = np.convolve(pad, np.ones(2 * k + 1) / (2 * k + 1), mode='same')[k:-k]
    crossfall = float(rng.choice([-1, 1]) * rng.uniform(0.01, 0.03))
    return Route(name=name, region=region, xy=xy, s=s, heading=heading, road_z=z,
                 crossfall=crossfall)


class RoadNetwork:
    """Nearest-road queries over all routes (for the ground height and object placement)."""

    def __init__(self, routes: Sequence[Route]) -> None:
        self.routes = routes
        self.pts = np.concatenate([r.xy for r in routes])
        self.owner = np.concatenate([np.full(len(r.s), i) for i, r in enumerate(routes)])
        self.index = np.concatenate([np.arange(len(r.s)) for r in routes])
        self.tree = cKDTree(self.pts)

    def nearest(self, xy: ArrayLike) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Distance to the nearest centreline point, its route index and sample index."""
        d, i = self.tree.query(np.asarray(xy, dtype=np.float64).reshape(-1, 2))
        return d, self.owner[i], self.index[i]

    def clearance(self, xy: ArrayLike) -> np.ndarray:
        """(K,) xy distance to the nearest road centreline."""
        return self.nearest(xy)[0]

    def ground_height(self, xy: ArrayLike, terrain: Terrain) -> np.ndarray:
        """(K,) ground height: the road surface near roads, blended into the terrain."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        d, owner, idx = self.nearest(xy)
        natural = terrain.height(xy[:, 0], xy[:, 1])
        road = np.empty(len(xy))
        for r_i, route in enumerate(self.routes):
            m = owner == r_i
            if not m.any():
                continue
            j = idx[m]
            h = route.heading[j]
            off = xy[m] - route.xy[j]
            lateral = -np.sin(h) * off[:, 0] + np.cos(h) * off[:, 1]
            lateral = np.clip(lateral, -SIDEWALK_OUTER, SIDEWALK_OUTER)
            road[m] = route.road_z[j] + route.crossfall * lateral
        w = np.clip((d - (SIDEWALK_OUTER + 1.0)) / 20.0, 0.0, 1.0)
        w = w * w * (3 - 2 * w)
        return (1 - w) * road + w * natural
