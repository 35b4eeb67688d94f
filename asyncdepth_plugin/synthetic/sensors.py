"""Sensor rigs of SynthTown and what they see: camera images and LiDAR sweeps.

Frames: ego (x forward, y left, z up), camera (x right, y down, z forward), LiDAR (as
mounted; the Lyft-like LIDAR_TOP is yawed 180 degrees from ego, as in real Lyft). Matrices
are ``src2dst`` 4x4 acting on column vectors.

Shapes: H x W pixels, B beams, A azimuth steps, P points.
"""
import functools
from dataclasses import dataclass
from typing import TYPE_CHECKING, Optional, Tuple

import numpy as np

if TYPE_CHECKING:
    from .presets import Preset
    from .scene import RayScene

__all__ = ['CameraSpec', 'LidarSpec', 'Rig', 'lyft_rig', 'ithaca_rig', 'render_camera',
           'scan_lidar', 'Lighting']

# ego <- camera axes, for a camera looking along ego +x
CAM_AXES = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


def _rot_z(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _pose(rot, t):
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = rot, t
    return m


@dataclass
class CameraSpec:
    """A pinhole camera: name, ``cam2ego`` (4, 4), intrinsics ``K`` (3, 3), (H, W)."""
    name: str
    cam2ego: np.ndarray
    K: np.ndarray
    hw: tuple


@dataclass
class LidarSpec:
    """A spinning LiDAR: ``lidar2ego`` (4, 4), beam elevations (B,) in radians, A azimuth
    steps, range limit, the number of columns written (5: x, y, z, intensity, ring;
    4: x, y, z, intensity), range noise sigma and dropout probability."""
    name: str
    lidar2ego: np.ndarray
    elevations: np.ndarray
    azimuth_steps: int
    max_range: float
    columns: int
    noise_sigma: float = 0.015
    dropout: float = 0.03


@dataclass
class Rig:
    cameras: list
    lidar: LidarSpec


def _camera(name, yaw, xyz, hw, f_ratio=0.72, pitch_down=0.0):
    h, w = hw
    k = np.array([[f_ratio * w, 0.0, w / 2.0], [0.0, f_ratio * w, h / 2.0], [0.0, 0.0, 1.0]])
    c, s = np.cos(pitch_down), np.sin(pitch_down)
    tilt = np.array([[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]])  # about camera x
    rot = _rot_z(yaw) @ CAM_AXES @ tilt.T
    return CameraSpec(name, _pose(rot, np.asarray(xyz, dtype=np.float64)), k, tuple(hw))


LYFT_CAMERAS = (('CAM_FRONT', 0.0), ('CAM_FRONT_RIGHT', -55.0), ('CAM_BACK_RIGHT', -110.0),
                ('CAM_BACK', 180.0), ('CAM_BACK_LEFT', 110.0), ('CAM_FRONT_LEFT', 55.0))


def lyft_rig(preset: 'Preset') -> Rig:
    """Six ring cameras (aspect of 1224x1024) and a 5-column LIDAR_TOP yawed 180 degrees."""
    cams = []
    for name, yaw_deg in LYFT_CAMERAS:
        yaw = np.deg2rad(yaw_deg)
        xyz = (1.2 + 0.4 * np.cos(yaw), 0.4 * np.sin(yaw), 1.65)
        cams.append(_camera(name, yaw, xyz, preset.lyft_img_hw, pitch_down=np.deg2rad(2.0)))
    lidar = LidarSpec('LIDAR_TOP', _pose(_rot_z(np.pi), np.array([1.1, 0.0, 1.85])),
                      np.deg2rad(np.linspace(-25.0, 12.0, preset.lyft_beams)),
                      preset.azimuth_steps, preset.lidar_range, columns=5)
    return Rig(cams, lidar)


def ithaca_rig(preset: 'Preset') -> Rig:
    """Two front cameras cam0 / cam2 (aspect of 1920x1208) and a 4-column LIDAR_TOP."""
    cams = [_camera('cam0', np.deg2rad(8.0), (1.6, 0.3, 1.55), preset.ithaca_img_hw,
                    f_ratio=0.75, pitch_down=np.deg2rad(1.5)),
            _camera('cam2', np.deg2rad(-8.0), (1.6, -0.3, 1.55), preset.ithaca_img_hw,
                    f_ratio=0.75, pitch_down=np.deg2rad(1.5))]
    lidar = LidarSpec('LIDAR_TOP', _pose(np.eye(3), np.array([0.9, 0.0, 1.95])),
                      np.deg2rad(np.linspace(-22.5, 22.5, preset.ithaca_beams)),
                      preset.azimuth_steps, preset.lidar_range, columns=4)
    return Rig(cams, lidar)


@dataclass
class Lighting:
    """Per-traversal light: sun direction (3,) (global, towards the sun), brightness,
    ambient fraction, sky colour (3,)."""
    sun: np.ndarray
    brightness: float
    ambient: float
    sky: np.ndarray

    @classmethod
    def sample(cls, rng: np.random.Generator) -> 'Lighting':
        az, el = rng.uniform(0, 2 * np.pi), np.deg2rad(rng.uniform(15, 65))
        sun = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
        return cls(sun=sun, brightness=float(rng.uniform(0.6, 1.25)),
                   ambient=float(rng.uniform(0.25, 0.45)),
                   sky=np.array([0.55, 0.7, 0.95]) * rng.uniform(0.8, 1.1, 3))


def _texture(points):
    """Deterministic fine-grained brightness variation of surfaces, (R,) around 1."""
    x, y, z = points[:, 0], points[:, 1], points[:, 2]
    n = (np.sin(3.1 * x + 1.7 * np.sin(0.9 * y)) * np.sin(2.7 * y + 1.3 * np.sin(1.1 * x))
         + 0.5 * np.sin(7.3 * x + 5.1 * z) * np.sin(6.7 * y - 4.3 * z))
    return 1.0 + 0.12 * n


@functools.lru_cache(maxsize=32)
def _pixel_rays(k_flat, hw):
    """Unit rays through the pixel centres in the camera frame (HW, 3), and the length of
    the z = 1 ray of each pixel (HW,), which converts ray distance to camera depth."""
    h, w = hw
    u, v = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    pix = np.stack([u.ravel(), v.ravel(), np.ones(h * w)], 1)
    d_cam = pix @ np.linalg.inv(np.asarray(k_flat).reshape(3, 3)).T   # z = 1
    norm = np.linalg.norm(d_cam, axis=1)
    unit = d_cam / norm[:, None]
    unit.setflags(write=False)
    norm.setflags(write=False)
    return unit, norm


def render_camera(scene: 'RayScene', cam2global: np.ndarray, K: np.ndarray,
                  hw: Tuple[int, int], light: Lighting,
                  rng: Optional[np.random.Generator] = None) -> Tuple[np.ndarray, np.ndarray]:
    """Render one camera image by ray casting.

    Args:
        scene (RayScene): What to see.
        cam2global (np.ndarray): (4, 4) camera pose.
        K (np.ndarray): (3, 3) intrinsics.
        hw (tuple[int, int]): (H, W).
        light (Lighting): Sun, brightness, sky.
        rng (np.random.Generator, optional): Sensor noise; None for a noiseless image.

    Returns:
        tuple[np.ndarray, np.ndarray]: image (H, W, 3) uint8 RGB, and depth (H, W): the
        camera-frame z of the surface seen at each pixel centre (inf where sky).
    """
    h, w = hw
    unit_cam, norm = _pixel_rays(tuple(np.asarray(K, dtype=np.float64).ravel()), (h, w))
    d_global = unit_cam @ cam2global[:3, :3].T
    origins = np.broadcast_to(cam2global[:3, 3], d_global.shape).copy()
    hit = scene.cast(origins, d_global)
    depth = hit['t'] / norm                                 # distance -> camera z
    n = hit['normal']
    facing = np.einsum('ij,ij->i', n, d_global) > 0
    n[facing] *= -1
    lambert = np.clip(n @ light.sun, 0.0, None)
    shade = light.ambient + (1 - light.ambient) * lambert
    pts = origins + d_global * np.where(hit['hit'], hit['t'], 0.0)[:, None]
    col = hit['color'] * (shade * _texture(pts))[:, None] * light.brightness
    # sky: brighter towards the horizon
    up = np.clip(d_global[:, 2], 0, 1)[:, None]
    sky = light.sky * (1.1 - 0.4 * up) * light.brightness
    img = np.where(hit['hit'][:, None], col, sky)
    if rng is not None:
        img = img + 0.012 * rng.standard_normal(img.shape, dtype=np.float32)
    img = (np.clip(img, 0, 1) * 255 + 0.5).astype(np.uint8).reshape(h, w, 3)
    return img, depth.reshape(h, w)


def scan_lidar(scene: 'RayScene', lidar2global: np.ndarray, spec: LidarSpec,
               rng: np.random.Generator) -> np.ndarray:
    """One LiDAR sweep by ray casting, with range noise and dropout.

    Args:
        scene (RayScene): What to see.
        lidar2global (np.ndarray): (4, 4) pose of the LiDAR.
        spec (LidarSpec): Beams, azimuths, range, columns, noise.
        rng (np.random.Generator): Noise and dropout draws.

    Returns:
        np.ndarray: (P, spec.columns) float32 points in the LiDAR frame: x, y, z,
        intensity (0-100) and, with 5 columns, the ring (beam index).
    """
    el = spec.elevations
    az = np.linspace(-np.pi, np.pi, spec.azimuth_steps, endpoint=False)
    ee, aa = np.meshgrid(el, az, indexing='ij')            # (B, A)
    d_lidar = np.stack([np.cos(ee) * np.cos(aa), np.cos(ee) * np.sin(aa), np.sin(ee)],
                       -1).reshape(-1, 3)
    ring = np.repeat(np.arange(len(el)), spec.azimuth_steps)
    rot = lidar2global[:3, :3]
    d_global = d_lidar @ rot.T
    origins = np.broadcast_to(lidar2global[:3, 3], d_global.shape).copy()
    hit = scene.cast(origins, d_global, max_dist=spec.max_range)
    keep = hit['hit'] & (rng.random(len(d_global)) >= spec.dropout)
    t = hit['t'][keep] + rng.normal(0, spec.noise_sigma, int(keep.sum()))
    xyz = d_lidar[keep] * t[:, None]
    cos_inc = np.abs(np.einsum('ij,ij->i', hit['normal'][keep], d_global[keep]))
    intensity = 100.0 * hit['reflect'][keep] * (0.3 + 0.7 * cos_inc)
    cols = [xyz, intensity[:, None]]
    if spec.columns == 5:
        cols.append(ring[keep][:, None].astype(np.float64))
    return np.concatenate(cols, 1).astype(np.float32)
