"""What stands in SynthTown: the static background and the traffic of each traversal.

Every object is a set of axis-aligned-in-its-own-frame boxes (buildings, walls, poles,
trees, vehicles as body + cabin, pedestrians, bicycles). Annotated objects (vehicles,
pedestrians, bicycles) also carry their annotation box: bottom centre, (l, w, h), yaw, in
the global frame; every part lies inside it.

Shapes: N objects, B boxes.
"""
from dataclasses import dataclass, field
from typing import List, Sequence, Tuple

import numpy as np

from .terrain import KERB_HEIGHT, ROAD_HALF_WIDTH, SIDEWALK_OUTER, RoadNetwork, Route, Terrain

__all__ = ['SizePrior', 'SIZE_PRIORS', 'Agent', 'place_static', 'place_traffic',
           'agent_pose', 'agent_boxes', 'rotation_zyx', 'TILTED_CLASSES']

# material reflectivity for the LiDAR intensity
REFLECT = dict(grass=0.25, road=0.12, marking=0.8, sidewalk=0.3, building=0.35, wall=0.4,
               pole=0.5, trunk=0.3, crown=0.2, paint=0.55, window=0.08, person=0.3,
               bicycle=0.45)


@dataclass(frozen=True)
class SizePrior:
    """Per-class size distribution: mean (l, w, h) and relative spread."""
    mean: tuple
    spread: float


SIZE_PRIORS = {
    'car': SizePrior((4.6, 1.9, 1.6), 0.10),
    'truck': SizePrior((7.5, 2.5, 3.1), 0.15),
    'bus': SizePrior((12.0, 2.8, 3.2), 0.08),
    'bicycle': SizePrior((1.75, 0.6, 1.25), 0.08),
    'pedestrian': SizePrior((0.6, 0.65, 1.72), 0.10),
}


def _sample_size(cls, rng):
    p = SIZE_PRIORS[cls]
    return np.asarray(p.mean) * np.clip(rng.normal(1.0, p.spread, 3), 0.7, 1.3)


@dataclass
class Agent:
    """An annotated object of one traversal (or a static parked car, in all of them).

    The object moves along its route: at time t it is at arclength ``s0 + speed * t`` (in
    its own direction) and lateral offset ``lateral``.
    """
    uid: str
    cls: str
    route: int
    s0: float
    lateral: float
    speed: float
    direction: int
    size: np.ndarray
    color: np.ndarray
    static: bool = False
    attribute: str = ''
    parts: list = field(default_factory=list)


def rotation_zyx(yaw: float, pitch: float = 0.0, roll: float = 0.0) -> np.ndarray:
    """(3, 3) ``Rz(yaw) @ Ry(pitch) @ Rx(roll)``: heading, then pitch (positive: nose
    down), then roll (positive: left side up). Its footprint heading
    ``atan2(R[1, 0], R[0, 0])`` is ``yaw``."""
    cy, sy, cp, sp, cr, sr = (np.cos(yaw), np.sin(yaw), np.cos(pitch), np.sin(pitch),
                              np.cos(roll), np.sin(roll))
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return rz @ ry @ rx


# classes that rest on the road surface and tilt with it (pedestrians stand upright)
TILTED_CLASSES = ('car', 'truck', 'bus', 'bicycle')


def agent_pose(agent: 'Agent', route: Route, t: float) -> Tuple[np.ndarray, float, np.ndarray]:
    """Bottom centre (3,), heading and rotation (3, 3) of ``agent`` at time ``t``.

    Vehicles and bicycles lie on the road surface: pitched by its grade along their
    heading and rolled by its crossfall (as the ego), so their annotated boxes are tilted
    as real ones are; pedestrians stand upright (rotation about z only).
    """
    s = agent.s0 + agent.direction * agent.speed * t
    x, y, z, h = route.point(s, agent.lateral)
    base = z + (KERB_HEIGHT if abs(agent.lateral) > ROAD_HALF_WIDTH else 0.0)
    forward = agent.direction > 0
    yaw = float(h) + (0.0 if forward else np.pi)
    pitch = roll = 0.0
    if agent.cls in TILTED_CLASSES:
        sign = 1.0 if forward else -1.0          # the grade and crossfall along its axes
        pitch = -np.arctan(sign * float(route.grade(s)))
        roll = np.arctan(sign * float(route.crossfall))
    return np.array([float(x), float(y), float(base)]), yaw, rotation_zyx(yaw, pitch, roll)


def _vehicle_parts(size, color):
    l, w, h = size
    body_h = 0.55 * h
    parts = [((0.0, 0.0, body_h / 2), (l, w, body_h), color, 'paint')]
    cab = (0.55 * l, 0.92 * w, h - body_h)
    parts.append(((-0.05 * l, 0.0, body_h + cab[2] / 2), cab, color * 0.35, 'window'))
    return parts


def _parts_for(cls, size, color):
    if cls in ('car', 'truck', 'bus'):
        return _vehicle_parts(size, color)
    l, w, h = size
    if cls == 'pedestrian':
        return [((0.0, 0.0, 0.42 * h), (0.7 * l, 0.7 * w, 0.84 * h), color, 'person'),
                ((0.0, 0.0, 0.92 * h), (0.35 * l, 0.35 * w, 0.16 * h),
                 np.array([0.8, 0.65, 0.5]), 'person')]
    # bicycle with rider
    return [((0.0, 0.0, 0.3 * h), (l, 0.25 * w, 0.5 * h), np.array([0.2, 0.2, 0.22]),
             'bicycle'),
            ((0.0, 0.0, 0.75 * h), (0.3 * l, 0.8 * w, 0.5 * h), color, 'person')]


def agent_boxes(agent: 'Agent', route: Route, t: float) -> List[tuple]:
    """Boxes of ``agent`` at time t: list of (centre (3,), size (3,), rotation (3, 3),
    colour, material)."""
    base, _, rot = agent_pose(agent, route, t)
    out = []
    for off, size, color, mat in agent.parts:
        centre = base + rot @ np.asarray(off, dtype=np.float64)
        out.append((centre, np.asarray(size, dtype=np.float64), rot, np.asarray(color), mat))
    return out


_PAINTS = np.array([[0.8, 0.1, 0.1], [0.1, 0.2, 0.7], [0.85, 0.85, 0.85], [0.1, 0.1, 0.1],
                    [0.5, 0.5, 0.55], [0.9, 0.75, 0.1], [0.2, 0.5, 0.25], [0.6, 0.3, 0.1]])
_CLOTHES = np.array([[0.2, 0.2, 0.6], [0.7, 0.2, 0.2], [0.15, 0.15, 0.15], [0.8, 0.8, 0.3],
                     [0.3, 0.6, 0.3]])


def _new_agent(uid, cls, route_idx, s0, lateral, speed, direction, rng, static=False,
               attribute=''):
    size = _sample_size(cls, rng)
    palette = _CLOTHES if cls in ('pedestrian', 'bicycle') else _PAINTS
    color = palette[rng.integers(len(palette))] * rng.uniform(0.8, 1.1)
    agent = Agent(uid=uid, cls=cls, route=route_idx, s0=s0, lateral=lateral, speed=speed,
                  direction=direction, size=size, color=np.clip(color, 0, 1), static=static,
                  attribute=attribute)
    agent.parts = _parts_for(cls, size, agent.color)
    return agent


def place_static(routes: Sequence[Route], network: RoadNetwork, terrain: Terrain,
                 rng: np.random.Generator) -> Tuple[list, List['Agent']]:
    """Background that every traversal sees, and the cars parked for good.

    Returns:
        tuple[list, list[Agent]]: boxes (centre, size, yaw, colour, material) of the
        background, and the permanently parked cars (annotated, attribute parked).
    """
    boxes, parked = [], []
    for r_i, route in enumerate(routes):
        for side in (-1, 1):
            s = rng.uniform(0, 10)
            while s < route.length:           # buildings and walls
                kind = rng.choice(['building', 'building', 'wall', 'gap'])
                length = rng.uniform(8, 22) if kind == 'building' else rng.uniform(6, 25)
                if kind != 'gap':
                    depth = rng.uniform(6, 14) if kind == 'building' else 0.3
                    height = rng.uniform(4, 16) if kind == 'building' else rng.uniform(1.2, 2.6)
                    lat = side * (SIDEWALK_OUTER + rng.uniform(1.5, 6.0) + depth / 2)
                    x, y, _, h = route.point(s + length / 2, lat)
                    foot = _footprint(x, y, h, length, depth)
                    if network.clearance(foot).min() > SIDEWALK_OUTER + 0.5:
                        z = network.ground_height(foot, terrain).min() - 0.5
                        color = (np.array([0.75, 0.7, 0.62]) if kind == 'wall' else
                                 rng.uniform(0.35, 0.9, 3) * np.array([1.0, 0.92, 0.85]))
                        boxes.append((np.array([x, y, z + (height + 0.5) / 2]),
                                      np.array([length, depth, height + 0.5]), float(h),
                                      color, kind))
                s += length + rng.uniform(1, 8)
            s = rng.uniform(0, 15)
            while s < route.length:           # poles
                x, y, z, h = route.point(s, side * (SIDEWALK_OUTER - 0.4))
                boxes.append((np.array([x, y, z + KERB_HEIGHT + 3.0]), np.array([0.2, 0.2, 6.0]),
                              float(h), np.array([0.45, 0.45, 0.5]), 'pole'))
                s += rng.uniform(18, 35)
            s = rng.uniform(0, 12)
            while s < route.length:           # trees
                lat = side * (SIDEWALK_OUTER + rng.uniform(0.8, 2.5))
                x, y, _, h = route.point(s, lat)
                if network.clearance([[x, y]])[0] > SIDEWALK_OUTER:
                    z = network.ground_height([[x, y]], terrain)[0]
                    trunk_h, crown = rng.uniform(2.0, 3.5), rng.uniform(2.0, 4.5)
                    boxes.append((np.array([x, y, z + trunk_h / 2]),
                                  np.array([0.35, 0.35, trunk_h]), 0.0,
                                  np.array([0.35, 0.25, 0.15]), 'trunk'))
                    boxes.append((np.array([x, y, z + trunk_h + crown / 2]),
                                  np.array([crown, crown, crown * 0.9]), float(rng.uniform(0, 1.5)),
                                  np.array([0.15, 0.45, 0.15]) * rng.uniform(0.7, 1.2), 'crown'))
                s += rng.uniform(10, 30)
            s = rng.uniform(5, 30)
            while s < route.length - 5:       # cars parked for good
                parked.append(_new_agent(f'parked-{r_i}-{side}-{len(parked)}', 'car', r_i, s,
                                         side * 4.0, 0.0, 1 if rng.random() < 0.5 else -1, rng,
                                         static=True, attribute='object_action_parked'))
                s += rng.uniform(15, 60)
    return boxes, parked


def _footprint(x, y, h, length, depth):
    c, s = np.cos(h), np.sin(h)
    corners = np.array([[a * length / 2, b * depth / 2] for a in (-1, 0, 1) for b in (-1, 0, 1)])
    return np.stack([x + c * corners[:, 0] - s * corners[:, 1],
                     y + s * corners[:, 0] + c * corners[:, 1]], 1)


def place_traffic(routes: Sequence[Route], rng: np.random.Generator, tag: str,
                  ego_lane: float, density: float = 1.0,
                  duration: float = 60.0) -> List['Agent']:
    """The transient objects of one traversal: different every time.

    Cars, trucks and buses drive in the oncoming lane or wait in the parking strips, some
    cars drive ahead in the ego lane at the ego's pace, pedestrians walk the sidewalks,
    bicycles ride along the sidewalk edge. Nothing is placed in the ego lane near the ego.

    Args:
        routes (list[Route]): Routes of the world.
        rng (np.random.Generator): This traversal's generator.
        tag (str): Unique prefix of the agents' ids.
        ego_lane (float): Lateral offset of the ego's lane (right lane: negative).
        density (float): Scale of the number of agents.
        duration (float): Length of the traversal in seconds (moving agents are spread so
            that they meet the ego).

    Returns:
        list[Agent]: The agents.
    """
    agents = []
    for r_i, route in enumerate(routes):
        per_100m = dict(car=2.5, truck=0.4, bus=0.3, pedestrian=3.0, bicycle=0.8)
        for cls, rate in per_100m.items():
            n = rng.poisson(rate * density * route.length / 100.0)
            for _ in range(n):
                s0 = rng.uniform(0, route.length)
                if cls == 'pedestrian':
                    side = rng.choice([-1, 1])
                    lat = side * rng.uniform(ROAD_HALF_WIDTH + 0.6, SIDEWALK_OUTER - 0.8)
                    speed = rng.choice([0.0, rng.uniform(0.8, 1.6)])
                    attr = 'object_action_walking' if speed > 0 else 'object_action_standing'
                elif cls == 'bicycle':
                    side = rng.choice([-1, 1])
                    lat = side * (ROAD_HALF_WIDTH + 0.6)
                    speed = rng.uniform(3.0, 6.0)
                    attr = 'object_action_driving_straight_forward'
                else:
                    mode = rng.choice(['oncoming', 'parked', 'ahead'], p=[0.5, 0.35, 0.15])
                    if mode == 'oncoming':
                        lat, speed = -ego_lane, rng.uniform(4.0, 12.0)
                        side, attr = -1, 'object_action_driving_straight_forward'
                        s0 = rng.uniform(0, route.length + speed * duration)
                    elif mode == 'parked':
                        lat, speed = rng.choice([-1, 1]) * 4.0, 0.0
                        side, attr = 1, 'object_action_parked'
                    else:
                        lat, speed, side = ego_lane, -1.0, 1  # speed set to the ego's later
                        attr = 'object_action_driving_straight_forward'
                        s0 = rng.uniform(25.0, 45.0)
                agents.append(_new_agent(f'{tag}-{cls}-{len(agents)}', cls, r_i, s0, lat,
                                         speed, int(side) if cls != 'pedestrian' else
                                         int(rng.choice([-1, 1])), rng, attribute=attr))
    return agents
