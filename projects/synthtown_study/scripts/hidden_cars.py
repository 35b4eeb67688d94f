"""Are the far cars without a LiDAR point visible to the camera? World SEED, study preset,
Ithaca365 layout, the held-out (latest) drive of each route, every STRIDE-th keyframe:
per annotated car in front of cam0 (centre projects into the image, 0-60 m), the LiDAR
rays that hit it (the scan's own ray cast, before dropout), the points the recorded scan
counts in its box, and the cam0 pixels that see it. Usage: SEED STRIDE"""
import sys

import numpy as np
from tqdm import tqdm

from asyncdepth_plugin.synthetic.presets import get_preset
from asyncdepth_plugin.synthetic.sensors import _pixel_rays, scan_lidar
from asyncdepth_plugin.synthetic.simulate import count_points_in_boxes
from asyncdepth_plugin.synthetic.world import SynthTown

seed, stride = int(sys.argv[1]), int(sys.argv[2])
preset = get_preset('study')
w = SynthTown(seed, preset, 'ithaca365')
rig = w.rig
cam = next(c for c in rig.cameras if c.name == 'cam0')
held = [t for t in w.traversals if t.k == preset.traversals - 1]
rows = []
for trav in held:
    times, ss = w.frame_times(trav)
    for k in tqdm(range(0, len(times), stride), desc=f'drive {trav.index}'):
        t, s = times[k], ss[k]
        e2g = w.ego2global(trav, s)
        scene = w.ray_scene(trav, t)
        l2g = e2g @ rig.lidar.lidar2ego
        el, az = rig.lidar.elevations, np.linspace(-np.pi, np.pi, rig.lidar.azimuth_steps, endpoint=False)
        ee, aa = np.meshgrid(el, az, indexing='ij')
        d = np.stack([np.cos(ee) * np.cos(aa), np.cos(ee) * np.sin(aa), np.sin(ee)], -1).reshape(-1, 3) @ l2g[:3, :3].T
        hl = scene.cast(np.broadcast_to(l2g[:3, 3], d.shape).copy(), d, max_dist=rig.lidar.max_range)
        lid_obj = hl['obj'][hl['hit']]
        pts = scan_lidar(scene, l2g, rig.lidar, np.random.default_rng([trav.seed, k]))
        pg = pts[:, :3].astype(np.float64) @ l2g[:3, :3].T + l2g[:3, 3]
        c2g = e2g @ cam.cam2ego
        unit, _ = _pixel_rays(tuple(np.asarray(cam.K, float).ravel()), tuple(cam.hw))
        dc = unit @ c2g[:3, :3].T
        hc = scene.cast(np.broadcast_to(c2g[:3, 3], dc.shape).copy(), dc)
        cam_obj = hc['obj'][hc['hit']]
        ag = w.agents_at(trav, t)
        boxes = [dict(bottom=b, size=np.asarray(a.size, float), rotation=r) for a, b, y, r in ag]
        npts = count_points_in_boxes(pg, boxes)
        g2c = np.linalg.inv(c2g)
        for i, (a, base, yaw, rot) in enumerate(ag):
            if a.cls != 'car':
                continue
            dist = float(np.hypot(*(base[:2] - e2g[:2, 3])))
            cc = g2c[:3, :3] @ (base + [0, 0, a.size[2] / 2]) + g2c[:3, 3]
            if dist > 60 or cc[2] <= 0.5:
                continue
            uv = (np.asarray(cam.K) @ cc)[:2] / cc[2]
            if not (0 <= uv[0] < cam.hw[1] and 0 <= uv[1] < cam.hw[0]):
                continue
            rows.append((dist, int((lid_obj == i).sum()), npts[i], int((cam_obj == i).sum()), int(a.static)))
r = np.array(rows, float)
print(f'{len(r)} car sightings (cam0, 0-60 m)')
for lo, hi in ((0, 30), (30, 50), (50, 60)):
    s = (r[:, 0] >= lo) & (r[:, 0] < hi)
    z = s & (r[:, 2] == 0)
    print(f'{lo}-{hi} m: {s.sum()} cars; recorded 0 points {z.sum() / max(s.sum(), 1):.1%}; '
          f'of those: LiDAR rays hitting them {np.mean(r[z, 1] > 0) if z.any() else 0:.1%}, '
          f'seen by >= 1 / >= 10 cam0 pixels {np.mean(r[z, 3] >= 1) if z.any() else 0:.1%} / '
          f'{np.mean(r[z, 3] >= 10) if z.any() else 0:.1%}, parked {np.mean(r[z, 4]) if z.any() else 0:.1%}; '
          f'cars with points: >= 10 pixels {np.mean(r[s & (r[:, 2] > 0), 3] >= 10):.1%}')
