"""SynthTown's geometry: recorded poses, LiDAR, cameras and annotations agree.

Everything is read back from the generated files through the Lyft SDK; the world is
regenerated from its seed only to know the true static surfaces and camera depths.
"""

import numpy as np
import pytest
import torch
from mmcv.ops import points_in_boxes_cpu

from asyncdepth_plugin.datasets.converters import global_boxes_of, sensor_poses
from asyncdepth_plugin.synthetic import SynthTown, get_preset
from asyncdepth_plugin.synthetic.scene import RayScene
from asyncdepth_plugin.synthetic.sensors import render_camera


@pytest.fixture(scope='module')
def world():
    return SynthTown(0, get_preset('tiny'), 'lyft')


def sensor2global(lyft_db, sd_token):
    s2e, e2g, _, cs = sensor_poses(lyft_db, sd_token)
    return e2g @ s2e, e2g, cs


def scene_samples(lyft_db, name):
    scene = next(s for s in lyft_db.scene if s['name'] == name)
    out, tok = [], scene['first_sample_token']
    while tok:
        out.append(lyft_db.get('sample', tok))
        tok = out[-1]['next']
    return out


def lidar_global(lyft_db, sample):
    sd_tok = sample['data']['LIDAR_TOP']
    path = lyft_db.get_sample_data_path(sd_tok)
    pts = np.fromfile(path, dtype=np.float32).reshape(-1, 5)
    l2g, e2g, _ = sensor2global(lyft_db, sd_tok)
    return pts, pts[:, :3].astype(np.float64) @ l2g[:3, :3].T + l2g[:3, 3], e2g


def gt_boxes_global(lyft_db, sample):
    return global_boxes_of(lyft_db, sample)[0]


def in_boxes(points, boxes, margin=0.0):
    """(P,) whether a point is inside any box (boxes bottom-centred, yaw only)."""
    ref = points[:1, :3].copy() if len(points) else np.zeros((1, 3))
    b = boxes.copy()
    b[:, :3] -= ref
    b[:, 2] -= margin
    b[:, 3:6] += 2 * margin
    idx = points_in_boxes_cpu(torch.tensor(points[None, :, :3] - ref, dtype=torch.float32),
                              torch.tensor(b[None], dtype=torch.float32))[0].numpy()
    return idx


@pytest.mark.parametrize('frame', [5, 12])
def test_static_points_of_two_drives_lie_on_the_same_surfaces(lyft_db, world, frame):
    static = RayScene(world.static_scene())
    a = scene_samples(lyft_db, 'north-0-drive00')[frame]
    _, pts_a, e2g_a = lidar_global(lyft_db, a)
    origin_a = sensor2global(lyft_db, a['data']['LIDAR_TOP'])[0][:3, 3]
    # the frame of drive 1 closest to this one: same place, other traffic, other pose
    b = min(scene_samples(lyft_db, 'north-0-drive01'),
            key=lambda s: np.linalg.norm(lidar_global(lyft_db, s)[2][:2, 3] - e2g_a[:2, 3]))
    _, pts_b, e2g_b = lidar_global(lyft_db, b)
    origin_b = sensor2global(lyft_db, b['data']['LIDAR_TOP'])[0][:3, 3]
    assert np.linalg.norm(e2g_a[:2, 3] - e2g_b[:2, 3]) < 3.0
    assert not np.allclose(e2g_a, e2g_b)   # different pose (speed, lateral offset)
    rng = np.random.default_rng(0)
    for sample, pts, origin in ((a, pts_a, origin_a), (b, pts_b, origin_b)):
        moving = in_boxes(pts, gt_boxes_global(lyft_db, sample), margin=0.3).max(1) > 0
        sub = pts[~moving]
        sub = sub[rng.choice(len(sub), size=min(2000, len(sub)), replace=False)]
        # cast the beam through each recorded point against the true static world
        rng_meas = np.linalg.norm(sub - origin, axis=1)
        dirs = (sub - origin) / rng_meas[:, None]
        hit = static.cast(np.broadcast_to(origin, sub.shape).copy(), dirs)
        assert hit['hit'].mean() > 0.99
        err = np.abs(hit['t'][hit['hit']] - rng_meas[hit['hit']])
        # range noise is N(0, 1.5 cm): 99 % within 6 cm of the true static surface
        assert np.quantile(err, 0.99) < 0.06, np.quantile(err, [0.5, 0.9, 0.99])


def test_transient_objects_differ_between_drives_but_parked_cars_stay(lyft_db):
    def objects(name):
        out = {}
        for s in scene_samples(lyft_db, name):
            for tok in s['anns']:
                a = lyft_db.get('sample_annotation', tok)
                attrs = [lyft_db.get('attribute', t)['name'] for t in a['attribute_tokens']]
                out.setdefault(a['instance_token'], (np.array(a['translation'][:2]), attrs))
        return list(out.values())
    d0, d1 = objects('north-0-drive00'), objects('north-0-drive01')
    c1 = np.array([p for p, _ in d1])

    def matched(p):
        return np.linalg.norm(c1 - p, axis=1).min() < 0.05
    same = [matched(p) for p, _ in d0]
    # every object seen again at exactly the same place is a parked car of the static world
    assert 0 < sum(same) < len(same) / 2
    assert all('object_action_parked' in attrs for (p, attrs), m in zip(d0, same) if m)


def test_num_lidar_pts_is_unknown_in_lyft_tables_and_counted_in_ithaca_ones(lyft_db,
                                                                          synthtown_ithaca):
    """As the real files: Lyft annotations say -1 (tools/create_data.py counts the points,
    tests/datasets/converters/test_frames.py), Ithaca365 ones hold the count of scan points."""
    for sample in scene_samples(lyft_db, 'south-0-drive02')[::5]:
        _, pts, _ = lidar_global(lyft_db, sample)
        boxes = gt_boxes_global(lyft_db, sample)
        assert (in_boxes(pts, boxes) > 0).sum() > 10
        assert {lyft_db.get('sample_annotation', t)['num_lidar_pts'] for t in sample['anns']} \
            == {-1}
    from asyncdepth_plugin.datasets import Ithaca365Tables
    db = Ithaca365Tables(synthtown_ithaca[0])
    counts = [a['num_lidar_pts'] for a in db.tables['sample_annotation']]
    assert min(counts) >= 0 and max(counts) > 10


def test_projected_lidar_depth_matches_the_camera_ray_depth(lyft_db, world, synthtown_lyft):
    name, k = 'north-0-drive01', 7
    sample = scene_samples(lyft_db, name)[k]
    trav = next(t for t in world.traversals if t.route == 0 and t.k == 1)
    times, _ = world.frame_times(trav)
    scene = world.ray_scene(trav, times[k])
    _, pts, _ = lidar_global(lyft_db, sample)
    checked = 0
    for cam in ('CAM_FRONT', 'CAM_BACK_LEFT'):
        c2g, _, cs = sensor2global(lyft_db, sample['data'][cam])
        sd = lyft_db.get('sample_data', sample['data'][cam])
        K = np.array(cs['camera_intrinsic'])
        hw = (sd['height'], sd['width'])
        _, depth = render_camera(scene, c2g, K, hw, trav.light)
        g2c = np.linalg.inv(c2g)
        pc = pts @ g2c[:3, :3].T + g2c[:3, 3]
        pc = pc[pc[:, 2] > 1.0]
        uv = pc @ K.T
        uv = uv[:, :2] / uv[:, 2:3]
        ok = (uv[:, 0] >= 0) & (uv[:, 0] < hw[1]) & (uv[:, 1] >= 0) & (uv[:, 1] < hw[0])
        pc, uv = pc[ok], uv[ok]
        assert len(pc) > 200
        # 1. at the pixel: the rendered depth of the pixel each point falls in
        z_pix = depth[uv[:, 1].astype(int), uv[:, 0].astype(int)]
        assert np.median(np.abs(pc[:, 2] - z_pix) / pc[:, 2]) < 0.02
        # 2. exactly: the camera ray through the projected point sees the point's depth,
        # unless the point is hidden from the camera (LiDAR/camera parallax at edges)
        rays = np.column_stack([uv, np.ones(len(uv))]) @ np.linalg.inv(K).T
        norm = np.linalg.norm(rays, axis=1)
        d = (rays / norm[:, None]) @ c2g[:3, :3].T
        hit = scene.cast(np.broadcast_to(c2g[:3, 3], d.shape).copy(), d)
        t_point = np.linalg.norm(pc, axis=1)          # the point lies on that ray
        # the gap along the ray, projected on the surface normal: the point's distance to
        # the surface the camera sees (depth differences blow up on grazing ground)
        gap = np.abs(hit['t'] - t_point) * np.abs(np.einsum('ij,ij->i', hit['normal'], d))
        assert np.median(gap) < 0.015 and np.mean(gap < 0.05) > 0.9, \
            np.quantile(gap, [0.5, 0.9, 0.95])
        checked += 1
    assert checked == 2


def test_vehicle_boxes_tilt_with_the_road_and_pedestrians_stand_upright(lyft_db):
    """The annotation quaternions carry the road's pitch and roll (as real Lyft boxes do),
    so a converter that drops the tilt would be caught by the devkit comparison."""
    from pyquaternion import Quaternion
    tilt = {}
    for a in lyft_db.sample_annotation:
        r = Quaternion(a['rotation']).rotation_matrix
        tilt.setdefault(a['category_name'], []).append(np.degrees(np.arccos(np.clip(r[2, 2],
                                                                                   -1, 1))))
    assert max(tilt['car']) > 0.5 and np.median(tilt['car']) > 0.2
    assert max(tilt.get('pedestrian', [0.0])) < 1e-3                 # degrees
