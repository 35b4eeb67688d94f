"""Recording a keyframe: the points of a tilted box are counted in its own frame."""
import numpy as np


def test_points_in_a_tilted_box_are_counted_in_its_own_frame():
    from asyncdepth_plugin.synthetic.objects import rotation_zyx
    from asyncdepth_plugin.synthetic.simulate import count_points_in_boxes
    rot = rotation_zyx(0.3, pitch=np.deg2rad(-10))           # nose up
    box = dict(bottom=np.zeros(3), size=np.array([4.0, 2.0, 1.5]), rotation=rot)
    top_front = rot @ np.array([1.9, 0.0, 1.45])             # inside, near the top front
    upright_only = rotation_zyx(0.3) @ np.array([1.9, 0.0, 0.02])   # below the tilted floor
    assert count_points_in_boxes(np.stack([top_front, upright_only]), [box]) == [1]
