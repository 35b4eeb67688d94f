"""SynthTown: a seeded world of hilly roads driven many times.

The same seed and preset always give the same world. The static background persists
across traversals; the traffic, the light, the speed and the lateral position of the ego
change with every traversal.

Layouts:
- ``lyft``: two regions, north (every centreline point at y >= cut + 10 m) and south
  (y <= cut - 10 m) of the geographic cut line; each region has its own routes; every
  drive of a route is one scene.
- ``ithaca365``: one long route (a commute) in one region; every drive of it is one
  scene, named by its date.
"""
from dataclasses import dataclass
from typing import TYPE_CHECKING, List, Tuple, Union

import numpy as np

from .objects import (
    REFLECT,
    Agent,
    agent_boxes,
    agent_pose,
    place_static,
    place_traffic,
    rotation_zyx,
)
from .scene import EmbreeMesh, MeshBuilder, RayScene, build_static_mesh
from .sensors import Lighting, ithaca_rig, lyft_rig
from .terrain import RoadNetwork, Terrain, make_route

if TYPE_CHECKING:
    from .presets import Preset

__all__ = ['SynthTown', 'Traversal', 'EGO_LANE']

EGO_LANE = -1.75  # right-hand traffic: the ego drives 1.75 m right of the centreline


@dataclass
class Traversal:
    """One drive of one route: a scene.

    Attributes:
        index (int): Global traversal index.
        route (int): Route index.
        k (int): Which drive of this route (0..traversals-1).
        speed (float): Mean ego speed (m/s).
        speed_amp (float): Amplitude of the ego's speed variation (m/s).
        lateral (float): Lateral offset of the ego from its lane centre (m).
        s_start (float): Arclength where the drive starts.
        light (Lighting): Sun and sky.
        agents (list[Agent]): The traffic of this drive (the parked cars excluded).
        start_time (float): Seconds since the epoch of the first frame.
        seed (int): Seed of this drive's sensor noise.
    """
    index: int
    route: int
    k: int
    speed: float
    speed_amp: float
    lateral: float
    s_start: float
    light: Lighting
    agents: list
    start_time: float
    seed: int


class SynthTown:
    """The world.

    Args:
        seed (int): World seed.
        preset (Preset): Size and sensors.
        fmt (str): 'lyft' or 'ithaca365'.
        region_cut_y (float): The y of the line between the two Lyft regions.
    """

    def __init__(self, seed: int, preset: 'Preset', fmt: str = 'lyft',
                 region_cut_y: float = 1000.0) -> None:
        if fmt not in ('lyft', 'ithaca365'):
            raise ValueError(f"fmt must be 'lyft' or 'ithaca365', got {fmt!r}")
        self.seed, self.preset, self.fmt, self.cut = int(seed), preset, fmt, region_cut_y
        ss = np.random.SeedSequence(self.seed)
        s_terrain, s_routes, s_static, s_trav = ss.spawn(4)
        self.terrain = Terrain(np.random.default_rng(s_terrain))
        self.routes = self._make_routes(np.random.default_rng(s_routes))
        self.network = RoadNetwork(self.routes)
        self.background, self.parked = place_static(self.routes, self.network, self.terrain,
                                                    np.random.default_rng(s_static))
        self.rig = lyft_rig(preset) if fmt == 'lyft' else ithaca_rig(preset)
        self.traversals = self._make_traversals(s_trav)
        self._static = None
        self._static_engine = None

    # ------------------------------------------------------------------ layout
    def _make_routes(self, rng):
        p = self.preset
        if self.fmt == 'ithaca365':
            length = 2 * p.routes_per_region * p.route_length
            return [make_route('commute', 'north', (-length / 2, self.cut + 200.0), 0.0,
                               length, self.terrain, rng, max_curvature=1 / 120.0)]
        routes = []
        for region, sign in (('north', 1), ('south', -1)):
            for k in range(p.routes_per_region):
                for _attempt in range(200):
                    y0 = self.cut + sign * (45.0 + 80.0 * k + rng.uniform(-10, 10))
                    heading = rng.choice([0.0, np.pi]) + rng.uniform(-0.12, 0.12)
                    x0 = -np.cos(heading) * p.route_length / 2 + rng.uniform(-30, 30)
                    r = make_route(f'{region}-{k}', region, (x0, y0), heading, p.route_length,
                                   self.terrain, rng)
                    ok = (r.xy[:, 1] - self.cut).min() > 12 if sign > 0 else \
                        (self.cut - r.xy[:, 1]).min() > 12
                    if ok and routes:
                        other = RoadNetwork(routes).clearance(r.xy)
                        ok = other.min() > 40.0
                    if ok:
                        routes.append(r)
                        break
                else:
                    raise RuntimeError(f'could not lay out route {region}-{k}')
        return routes

    def _make_traversals(self, seed_seq):
        p = self.preset
        out = []
        children = seed_seq.spawn(len(self.routes) * p.traversals)
        base_time = 1557000000.0  # 2019-05-04
        for r_i, route in enumerate(self.routes):
            for k in range(p.traversals):
                idx = r_i * p.traversals + k
                rng = np.random.default_rng(children[idx])
                speed = float(rng.uniform(7.0, 11.0))
                s_start = float(rng.uniform(0.0, 3.0))
                duration = (route.length - 6.0 - s_start) / speed
                agents = place_traffic([route], rng, f't{idx}', EGO_LANE, p.traffic_density,
                                       duration)
                for a in agents:
                    a.route = r_i
                    if a.speed < 0:       # drives ahead of the ego, at its pace
                        a.speed = speed
                        a.s0 = s_start + a.s0
                out.append(Traversal(
                    index=idx, route=r_i, k=k, speed=speed,
                    speed_amp=float(rng.uniform(0.0, 0.8)),
                    lateral=float(rng.uniform(-0.4, 0.4)), s_start=s_start,
                    light=Lighting.sample(rng), agents=agents,
                    start_time=base_time + 86400.0 * (3 * k + 1) + 3600.0 * rng.uniform(7, 18)
                    + 600.0 * r_i,
                    seed=int(rng.integers(2**31))))
        return out

    # ------------------------------------------------------------------ driving
    def ego_arclength(self, trav: Traversal, t: Union[float, np.ndarray]
                      ) -> Union[float, np.ndarray]:
        """Ego arclength at time(s) t: mean speed with a slow speed variation."""
        omega = 2 * np.pi / 12.0
        return trav.s_start + trav.speed * t + trav.speed_amp / omega * np.sin(omega * t)

    def frame_times(self, trav: Traversal) -> Tuple[np.ndarray, np.ndarray]:
        """Keyframe times (s from the drive's start) and ego arclengths, (K,) each.

        Lyft: every ``1 / frame_hz`` seconds. Ithaca365: when the ego passes the places
        ``p * place_spacing`` along the route, so every drive has a frame at every place.
        """
        end = self.routes[trav.route].length - 6.0
        t_end = (end - trav.s_start) / (trav.speed - trav.speed_amp)
        if self.fmt == 'lyft':
            times = np.arange(0.0, t_end, 1.0 / self.preset.frame_hz)
            ss = self.ego_arclength(trav, times)
            keep = ss <= end
            return times[keep], ss[keep]
        grid = np.linspace(0.0, t_end, int(t_end * 200) + 2)
        s_grid = self.ego_arclength(trav, grid)          # increasing: speed > amplitude
        sp = self.preset.place_spacing
        places = np.arange(np.ceil(trav.s_start / sp), np.floor(end / sp) + 1) * sp
        times = np.interp(places, s_grid, grid)
        return times, places

    def ego2global(self, trav: Traversal, s: float) -> np.ndarray:
        """(4, 4) ego pose at arclength s: on the road surface, pitch and roll following it."""
        route = self.routes[trav.route]
        lat = EGO_LANE + trav.lateral
        x, y, z, h = route.point(s, lat)
        pitch = -np.arctan(route.grade(s))   # nose up on an uphill grade
        roll = np.arctan(route.crossfall)
        m = np.eye(4)
        m[:3, :3] = rotation_zyx(float(h), float(pitch), float(roll))
        m[:3, 3] = [float(x), float(y), float(z)]
        return m

    # ------------------------------------------------------------------ scene at an instant
    def static_scene(self) -> tuple:
        """The static mesh (built on first use)."""
        if self._static is None:
            xy = np.concatenate([r.xy for r in self.routes])
            pad = 70.0
            bounds = (xy[:, 0].min() - pad, xy[:, 1].min() - pad, xy[:, 0].max() + pad,
                      xy[:, 1].max() + pad)
            mb = build_static_mesh(self.routes, self.network, self.terrain, self.background,
                                   bounds, rng=np.random.default_rng(self.seed + 7))
            self._static = mb.build()
        return self._static

    def agents_of(self, trav: Traversal) -> List[Agent]:
        """Annotated objects present in a drive: its traffic and the parked cars of its route."""
        return [a for a in self.parked if a.route == trav.route] + list(trav.agents)

    def agents_at(self, trav: Traversal, t: float) -> List[tuple]:
        """(agent, bottom centre (3,), heading, rotation (3, 3)) of the agents on the road
        at time t."""
        out = []
        route = self.routes[trav.route]
        for a in self.agents_of(trav):
            s = a.s0 + a.direction * a.speed * t
            if 0.0 <= s <= route.length:
                out.append((a, *agent_pose(a, route, t)))
        return out

    def ray_scene(self, trav: Traversal, t: float) -> RayScene:
        """RayScene of the static world plus the traffic at time t."""
        mb = MeshBuilder()
        route = self.routes[trav.route]
        for i, (a, *_) in enumerate(self.agents_at(trav, t)):
            for centre, size, rot, color, mat in agent_boxes(a, route, t):
                mb.add_box(centre, size, rot, color, REFLECT[mat], obj=i)
        if self._static_engine is None:
            self._static_engine = EmbreeMesh(self.static_scene())
        return RayScene(self._static_engine, mb.build())
