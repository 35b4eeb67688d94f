"""Triangle meshes of SynthTown and ray casting against them (trimesh + Embree).

The static mesh (ground, roads, kerbs, sidewalks, markings, background objects) is built
once per world, and so is its Embree acceleration structure; the traffic of one instant is
a small second mesh. A ray's hit is the
nearer of the two. Cameras and LiDAR use the same meshes and the same ray engine, so
their geometry agrees by construction.

Shapes: V vertices, F faces, R rays.
"""
from typing import Optional, Sequence, Tuple, Union

import numpy as np
import trimesh
from numpy.typing import ArrayLike

from .objects import REFLECT
from .terrain import KERB_HEIGHT, ROAD_HALF_WIDTH, SIDEWALK_OUTER, RoadNetwork, Route, Terrain

__all__ = ['MeshBuilder', 'build_static_mesh', 'EmbreeMesh', 'RayScene']

# unit cube corners and outward triangles (same as trimesh.creation.box)
_UNIT = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
_CUBE_V = np.asarray(_UNIT.vertices)
_CUBE_F = np.asarray(_UNIT.faces)


class MeshBuilder:
    """Accumulates triangles with per-face colour, LiDAR reflectivity and object id."""

    def __init__(self):
        self.v, self.f, self.color, self.reflect, self.obj = [], [], [], [], []
        self.nv = 0

    def add(self, vertices: np.ndarray, faces: np.ndarray, color: ArrayLike, reflect: float,
            obj: int = -1) -> None:
        """Add a triangle soup; ``color`` (3,) or (F, 3)."""
        vertices = np.asarray(vertices, dtype=np.float64)
        faces = np.asarray(faces, dtype=np.int64)
        self.v.append(vertices)
        self.f.append(faces + self.nv)
        self.nv += len(vertices)
        self.color.append(np.broadcast_to(np.asarray(color, dtype=np.float32),
                                          (len(faces), 3)))
        self.reflect.append(np.full(len(faces), reflect, dtype=np.float32))
        self.obj.append(np.full(len(faces), obj, dtype=np.int64))

    def add_box(self, centre: np.ndarray, size: np.ndarray, rotation: Union[float, np.ndarray],
                color: ArrayLike, reflect: float, obj: int = -1) -> None:
        """A box at ``centre`` (its middle) of ``size``; ``rotation`` a yaw (rad) or a
        (3, 3) rotation."""
        rot = np.asarray(rotation, dtype=np.float64)
        if rot.ndim == 0:
            c, s = np.cos(rot), np.sin(rot)
            rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
        self.add((_CUBE_V * size) @ rot.T + centre, _CUBE_F, color, reflect, obj)

    def build(self) -> Tuple[Optional[trimesh.Trimesh], Optional[np.ndarray],
                             Optional[np.ndarray], Optional[np.ndarray]]:
        """Returns (trimesh.Trimesh, face colour (F, 3), reflectivity (F,), object id (F,))."""
        if not self.v:
            return None, None, None, None
        mesh = trimesh.Trimesh(np.concatenate(self.v), np.concatenate(self.f), process=False)
        return (mesh, np.concatenate(self.color), np.concatenate(self.reflect),
                np.concatenate(self.obj))


def _ribbon(route, l0, l1, dz0, dz1, step, s_from=0.0, s_to=None):
    """Quad strip between lateral offsets l0 and l1 (heights offset dz0, dz1)."""
    s_to = route.length if s_to is None else s_to
    s = np.arange(s_from, s_to + 1e-6, step)
    if len(s) < 2:
        return None, None
    x0, y0, z0, _ = route.point(s, l0)
    x1, y1, z1, _ = route.point(s, l1)
    v = np.concatenate([np.stack([x0, y0, z0 + dz0], 1), np.stack([x1, y1, z1 + dz1], 1)])
    n = len(s)
    i = np.arange(n - 1)
    # counter-clockwise seen from above when l1 > l0 (normal up)
    f = np.concatenate([np.stack([i, i + 1, n + i], 1), np.stack([i + 1, n + i + 1, n + i], 1)])
    if l1 < l0:
        f = f[:, ::-1]
    return v, f


def build_static_mesh(routes: Sequence[Route], network: RoadNetwork, terrain: Terrain,
                      background: list, bounds: Tuple[float, float, float, float],
                      grid: float = 2.5,
                      rng: Optional[np.random.Generator] = None) -> MeshBuilder:
    """The static scene: terrain grid, roads with kerbs, sidewalks, markings, background.

    Args:
        routes (list[Route]): The roads.
        network (RoadNetwork): Nearest-road queries.
        terrain (Terrain): The natural ground.
        background (list): Boxes (centre, size, yaw, colour, material) from place_static.
        bounds (tuple): (xmin, ymin, xmax, ymax) of the ground grid.
        grid (float): Ground grid step in metres.
        rng (np.random.Generator, optional): Colour jitter of the ground faces.

    Returns:
        MeshBuilder: With everything added.
    """
    rng = rng or np.random.default_rng(0)
    mb = MeshBuilder()
    xmin, ymin, xmax, ymax = bounds
    xs = np.arange(xmin, xmax + grid, grid)
    ys = np.arange(ymin, ymax + grid, grid)
    gx, gy = np.meshgrid(xs, ys)
    xy = np.stack([gx.ravel(), gy.ravel()], 1)
    gz = network.ground_height(xy, terrain)
    # keep the grid under the road and sidewalk surfaces
    gz = gz - np.where(network.clearance(xy) < SIDEWALK_OUTER + 2.0, 0.3, 0.0)
    nx, ny = len(xs), len(ys)
    idx = np.arange(nx * ny).reshape(ny, nx)
    a, b = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel()
    c, d = idx[1:, :-1].ravel(), idx[1:, 1:].ravel()
    faces = np.concatenate([np.stack([a, b, d], 1), np.stack([a, d, c], 1)])
    grass = np.array([0.32, 0.5, 0.22]) * rng.uniform(0.8, 1.15, (len(faces), 1))
    mb.add(np.column_stack([xy, gz]), faces, grass, REFLECT['grass'])
    for route in routes:
        for l0, l1, dz0, dz1, color, mat in [
                (-ROAD_HALF_WIDTH, ROAD_HALF_WIDTH, 0.0, 0.0, (0.22, 0.22, 0.24), 'road'),
                (ROAD_HALF_WIDTH, SIDEWALK_OUTER, KERB_HEIGHT, KERB_HEIGHT, (0.6, 0.58, 0.55),
                 'sidewalk'),
                (-SIDEWALK_OUTER, -ROAD_HALF_WIDTH, KERB_HEIGHT, KERB_HEIGHT, (0.6, 0.58, 0.55),
                 'sidewalk')]:
            v, f = _ribbon(route, l0, l1, dz0, dz1, step=1.0)
            mb.add(v, f, color, REFLECT[mat])
        for side in (-1, 1):  # kerb faces: vertical strips at the road edge
            lat = side * ROAD_HALF_WIDTH
            s = np.arange(0.0, route.length + 1e-6, 1.0)
            x, y, z, _ = route.point(s, lat)
            n = len(s)
            v = np.concatenate([np.stack([x, y, z], 1), np.stack([x, y, z + KERB_HEIGHT], 1)])
            i = np.arange(n - 1)
            f = np.concatenate([np.stack([i, i + 1, n + i], 1),
                                np.stack([i + 1, n + i + 1, n + i], 1)])
            mb.add(v, f if side > 0 else f[:, ::-1], (0.7, 0.7, 0.68), REFLECT['sidewalk'])
        # dashed centre line and solid edge lines
        for start in np.arange(0.0, route.length - 3.0, 9.0):
            v, f = _ribbon(route, -0.08, 0.08, 0.01, 0.01, step=1.5, s_from=start,
                           s_to=start + 3.0)
            if v is not None:
                mb.add(v, f, (0.92, 0.92, 0.88), REFLECT['marking'])
        for side in (-1, 1):
            lo, hi = side * (ROAD_HALF_WIDTH - 2.4), side * (ROAD_HALF_WIDTH - 2.25)
            v, f = _ribbon(route, min(lo, hi), max(lo, hi), 0.01, 0.01, step=1.0)
            mb.add(v, f, (0.9, 0.9, 0.9), REFLECT['marking'])
    for centre, size, yaw, color, mat in background:
        mb.add_box(centre, size, yaw, color, REFLECT[mat])
    return mb


class EmbreeMesh:
    """One triangle mesh in an Embree scene (embreex), queried for first hits.

    Vertices are stored in float32 relative to the mesh's lower corner, so global
    coordinates of a few kilometres keep sub-millimetre precision.

    Args:
        part (tuple): (mesh, colour, reflectivity, object id) from MeshBuilder.build().
    """

    def __init__(self, part: tuple) -> None:
        from embreex import rtcore_scene
        from embreex.mesh_construction import TriangleMesh
        self.mesh, self.color, self.reflect, self.obj = part
        vertices = np.asarray(self.mesh.vertices, dtype=np.float64)
        self.origin = vertices.min(axis=0)
        self.scene = rtcore_scene.EmbreeScene()
        TriangleMesh(scene=self.scene, vertices=(vertices - self.origin).astype(np.float32),
                     indices=np.asarray(self.mesh.faces, dtype=np.int32))
        self.normals = np.asarray(self.mesh.face_normals)

    def first_hits(self, origins: np.ndarray,
                   directions: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """(R,) distance of the first hit (inf: none) and (R,) face index (-1: none)."""
        out = self.scene.run((origins - self.origin).astype(np.float32),
                             directions.astype(np.float32), output=1)
        face = np.asarray(out['primID'], dtype=np.int64)
        t = np.where(face >= 0, np.asarray(out['tfar'], dtype=np.float64), np.inf)
        return t, face


class RayScene:
    """First hits of rays against a static mesh and an optional dynamic one.

    Args:
        static (EmbreeMesh | tuple): The static world (pass an EmbreeMesh to reuse one).
        dynamic (tuple, optional): (mesh, colour, reflectivity, object id) of the traffic
            of one instant.
    """

    def __init__(self, static: Union[EmbreeMesh, tuple], dynamic: Optional[tuple] = None) -> None:
        self.parts = []
        for part in (static, dynamic):
            if isinstance(part, EmbreeMesh):
                self.parts.append(part)
            elif part is not None and part[0] is not None:
                self.parts.append(EmbreeMesh(part))

    def cast(self, origins: np.ndarray, directions: np.ndarray,
             max_dist: float = np.inf) -> dict:
        """Nearest hit of each ray.

        Args:
            origins (np.ndarray): (R, 3) ray origins (global).
            directions (np.ndarray): (R, 3) unit directions.
            max_dist (float): Hits farther than this count as misses.

        Returns:
            dict: ``hit`` (R,) bool, ``t`` (R,) distance (inf for misses), ``color`` (R, 3),
            ``reflect`` (R,), ``normal`` (R, 3), ``obj`` (R,) object id (-1: background).
        """
        r = len(origins)
        t = np.full(r, np.inf)
        color = np.zeros((r, 3), np.float32)
        reflect = np.zeros(r, np.float32)
        normal = np.zeros((r, 3))
        obj = np.full(r, -1, np.int64)
        for part in self.parts:
            dist, face = part.first_hits(origins, directions)
            better = np.nonzero(dist < t)[0]
            f = face[better]
            t[better] = dist[better]
            color[better] = part.color[f]
            reflect[better] = part.reflect[f]
            normal[better] = part.normals[f]
            obj[better] = part.obj[f]
        hit = np.isfinite(t) & (t <= max_dist)
        t[~hit] = np.inf
        return dict(hit=hit, t=t, color=color, reflect=reflect, normal=normal, obj=obj)
