"""Preview pictures of a SynthTown dataset: look before you train.

- ``camera_lidar_boxes.png``: every camera of one keyframe, LiDAR points projected and
  coloured by depth, annotation boxes drawn as 3D wireframes;
- ``bev_map.png``: the routes, every drive's ego trajectory (one colour per drive),
  the region cut line, the static background footprints.
"""
import os.path as osp
from typing import TYPE_CHECKING, List, Optional

import numpy as np

from ..structures import project_to_image
from ..utils import atomic_write
from .simulate import simulate_frame

if TYPE_CHECKING:
    from .world import SynthTown

__all__ = ['write_previews']

_EDGES = [(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4), (0, 4), (1, 5),
          (2, 6), (3, 7)]


def _box_corners(b):
    l, w, h = b['size']
    x = np.array([1, 1, -1, -1, 1, 1, -1, -1]) * l / 2
    y = np.array([1, -1, -1, 1, 1, -1, -1, 1]) * w / 2
    z = np.array([0, 0, 0, 0, 1, 1, 1, 1]) * h
    return np.stack([x, y, z], 1) @ np.asarray(b['rotation']).T + b['bottom']


def _save(fig, path):
    import matplotlib.pyplot as plt
    atomic_write(path, lambda f: fig.savefig(f, format='png', dpi=110, bbox_inches='tight'))
    plt.close(fig)


def write_previews(world: 'SynthTown', out_dir: str, drive: int = 0,
                   frame: Optional[int] = None) -> List[str]:
    """Write the preview PNGs into ``out_dir/preview``; returns their paths."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    trav = world.traversals[drive]
    times, arcs = world.frame_times(trav)
    k = len(times) // 2 if frame is None else frame
    fr = simulate_frame(world, trav, k, times[k], arcs[k])
    lidar2global = fr.ego2global @ world.rig.lidar.lidar2ego
    pts = fr.points[:, :3].astype(np.float64) @ lidar2global[:3, :3].T + lidar2global[:3, 3]
    cams = world.rig.cameras
    cols = 3 if len(cams) > 2 else len(cams)
    rows = int(np.ceil(len(cams) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.6 * rows), squeeze=False)
    for ax, cam in zip(axes.ravel(), cams):
        img = fr.images[cam.name]
        h, w = img.shape[:2]
        global2cam = np.linalg.inv(fr.ego2global @ cam.cam2ego)
        pc = pts @ global2cam[:3, :3].T + global2cam[:3, 3]
        front = pc[:, 2] > 0.5
        uv, _ = project_to_image(pc[front], cam.K)
        inside = (uv[:, 0] >= 0) & (uv[:, 0] < w) & (uv[:, 1] >= 0) & (uv[:, 1] < h)
        ax.imshow(img)
        sc = ax.scatter(uv[inside, 0], uv[inside, 1], c=pc[front][inside, 2], s=0.25,
                        cmap='turbo', vmin=0, vmax=50)
        for b in fr.boxes:
            cc = _box_corners(b) @ global2cam[:3, :3].T + global2cam[:3, 3]
            if (cc[:, 2] < 0.5).any():
                continue
            p, _ = project_to_image(cc, cam.K)
            if not ((p[:, 0] > 0) & (p[:, 0] < w) & (p[:, 1] > 0) & (p[:, 1] < h)).any():
                continue
            for i, j in _EDGES:
                ax.plot(p[[i, j], 0], p[[i, j], 1], color='white', lw=0.8)
        ax.set_xlim(0, w)
        ax.set_ylim(h, 0)
        ax.set_title(cam.name, fontsize=9)
        ax.axis('off')
    for ax in axes.ravel()[len(cams):]:
        ax.axis('off')
    fig.colorbar(sc, ax=axes.ravel().tolist(), shrink=0.6, label='LiDAR depth (m)')
    fig.suptitle(f'drive {trav.index}, keyframe {k}: {len(fr.points)} LiDAR points, '
                 f'{len(fr.boxes)} annotated objects', fontsize=10)
    out = [osp.join(out_dir, 'preview', 'camera_lidar_boxes.png')]
    _save(fig, out[0])

    fig, ax = plt.subplots(figsize=(9, 7))
    for centre, size, yaw, _, mat in world.background:
        if mat in ('building', 'wall'):
            c, s = np.cos(yaw), np.sin(yaw)
            x = np.array([1, 1, -1, -1, 1]) * size[0] / 2
            y = np.array([1, -1, -1, 1, 1]) * size[1] / 2
            ax.fill(centre[0] + c * x - s * y, centre[1] + s * x + c * y, color='0.75', lw=0)
    cmap = plt.get_cmap('tab10')
    for t in world.traversals:
        _, ss = world.frame_times(t)
        xy = np.array([world.ego2global(t, s)[:2, 3] for s in ss])
        ax.plot(xy[:, 0], xy[:, 1], '.-', ms=2, lw=0.6, color=cmap(t.k % 10),
                label=f'drive {t.k}' if t.route == 0 else None)
    for r in world.routes:
        ax.text(r.xy[0, 0], r.xy[0, 1], r.name, fontsize=8)
    if world.fmt == 'lyft':
        ax.axhline(world.cut, color='red', ls='--', lw=1, label=f'region cut y={world.cut:g}')
    ax.set_aspect('equal')
    ax.set(xlabel='global x (m)', ylabel='global y (m)',
           title=f'SynthTown seed {world.seed}, {world.preset.name}: routes and drives')
    ax.legend(fontsize=7, loc='best')
    out.append(osp.join(out_dir, 'preview', 'bev_map.png'))
    _save(fig, out[1])
    return out
