"""The rays of SynthTown's sensors (asyncdepth_plugin/synthetic/sensors)."""
import numpy as np

from asyncdepth_plugin.synthetic.sensors import LidarSpec, lidar_rays, pixel_rays


def test_pixel_rays_go_through_the_pixel_centres():
    K = np.array([[50.0, 0.0, 20.0], [0.0, 50.0, 10.0], [0.0, 0.0, 1.0]])
    unit, norm = pixel_rays(K, (20, 40))
    assert unit.shape == (800, 3) and norm.shape == (800,)
    np.testing.assert_allclose(np.linalg.norm(unit, axis=1), 1.0)
    # row by row: pixel (u, v) = (col + 0.5, row + 0.5) projects back onto itself
    row, col = 7, 31
    d = unit[row * 40 + col] * norm[row * 40 + col]
    assert np.isclose(d[2], 1.0)
    np.testing.assert_allclose((K @ d)[:2], [col + 0.5, row + 0.5])
    assert not unit.flags.writeable
    assert pixel_rays(K.copy(), (20, 40))[0] is unit          # cached by value


def test_lidar_rays_beam_by_beam():
    spec = LidarSpec('top', np.eye(4), np.radians([-10.0, 0.0, 5.0]), azimuth_steps=8,
                     max_range=50.0, columns=5)
    rays = lidar_rays(spec)
    assert rays.shape == (24, 3)
    np.testing.assert_allclose(np.linalg.norm(rays, axis=1), 1.0)
    np.testing.assert_allclose(np.degrees(np.arcsin(rays[:, 2])).reshape(3, 8),
                               np.repeat([[-10.0], [0.0], [5.0]], 8, axis=1), atol=1e-9)
    az = np.degrees(np.arctan2(rays[8:16, 1], rays[8:16, 0]))
    np.testing.assert_allclose(az, [-180, -135, -90, -45, 0, 45, 90, 135], atol=1e-9)
