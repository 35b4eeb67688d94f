"""A drive drawn: the video frame (boxes where the camera sees them, the BEV) and the GIF
where no MP4 writer opens (:mod:`asyncdepth_plugin.visualization.drive`; the drive run,
tools/infer.py, is tests/apis/test_run_drive.py's)."""
import os.path as osp

import numpy as np
import pytest

from asyncdepth_plugin.visualization import drive as drive_mod


def test_a_gif_where_no_mp4_writer_opens(tmp_path, monkeypatch):
    import cv2

    class Closed:
        def __init__(self, *a):
            pass

        def isOpened(self):
            return False
    monkeypatch.setattr(cv2, 'VideoWriter', Closed)
    frames = [np.full((20, 30, 3), i * 40, np.uint8) for i in range(3)]
    path = drive_mod.write_video(frames, str(tmp_path / 'v.mp4'))
    assert path.endswith('.gif') and osp.getsize(path) > 0
    from PIL import Image
    assert Image.open(path).n_frames == 3
    with pytest.raises(ValueError, match='no frames'):
        drive_mod.write_video([], str(tmp_path / 'w.mp4'))


def test_boxes_land_where_the_camera_sees_them():
    # a box 10 m ahead of a camera at the LiDAR origin looking along x: drawn in the
    # middle of the image, and the BEV (ego at the bottom centre, 60 m ahead) shows it
    # 10/60 of the height above the ego, centred
    img = np.zeros((100, 160, 3), np.uint8)
    l2c = np.array([[0, -1, 0, 0], [0, 0, -1, 0], [1, 0, 0, 0], [0, 0, 0, 1.0]])
    k = np.array([[80, 0, 80, 0], [0, 80, 50, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
    box = np.array([[10.0, 0, -0.5, 4, 2, 1.5, 0]])
    out = drive_mod.draw_drive_frame(img, k, l2c, box, np.zeros((0, 7)))
    s = out.shape[0] // 100
    assert out.shape[1] == 2 * 160 * s + out.shape[0]
    left = out[:, :160 * s]
    ys, xs = np.nonzero(left[..., 1] > 100)
    assert len(xs) and abs(xs.mean() - 80 * s) < 10 * s and abs(ys.mean() - 50 * s) < 20 * s
    bev = out[:, 2 * 160 * s:]
    ys, xs = np.nonzero((bev[..., 1] > 150) & (bev[..., 0] < 120))     # green, not grey
    h = bev.shape[0]
    assert len(ys) and abs(ys.mean() - h * (1 - 10 / 60)) < 0.05 * h
    assert abs(xs.mean() - h / 2) < 0.05 * h


def test_the_past_depth_panel_draws_the_past_points_by_depth():
    # points on a wall 10 m ahead fill the middle of the past-depth panel with colour;
    # the image panel stays as it was
    img = np.full((100, 160, 3), 90, np.uint8)
    l2c = np.array([[0, -1, 0, 0], [0, 0, -1, 0], [1, 0, 0, 0], [0, 0, 0, 1.0]])
    k = np.array([[80, 0, 80, 0], [0, 80, 50, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
    y, z = np.meshgrid(np.linspace(-3, 3, 40), np.linspace(-2, 2, 30))
    wall = np.stack([np.full(y.size, 10.0), y.ravel(), z.ravel()], 1)
    out = drive_mod.draw_drive_frame(img, k, l2c, np.zeros((0, 7)), np.zeros((0, 7)),
                                     past_points=wall).astype(int)
    s = out.shape[0] // 100
    middle = out[:, 160 * s:2 * 160 * s]
    coloured = (middle.max(2) - middle.min(2)) > 60
    ys, xs = np.nonzero(coloured)
    assert coloured.mean() > 0.05          # the wall covers about a tenth of it
    assert abs(xs.mean() - 80 * s) < 10 * s and abs(ys.mean() - 50 * s) < 10 * s
    left = out[:, :160 * s]
    assert ((left.max(2) - left.min(2)) > 60).mean() < 0.01
