"""Greedy matching and the frame offsets it reads (asyncdepth_plugin/evaluation/accumulate)."""
import numpy as np
import pytest

from asyncdepth_plugin.evaluation import frame_offsets, greedy_match


def test_frame_offsets_delimit_each_frames_boxes():
    np.testing.assert_array_equal(frame_offsets(np.array([0, 0, 2, 2, 2]), 4),
                                  [0, 2, 2, 5, 5])
    np.testing.assert_array_equal(frame_offsets(np.zeros(0, np.int64), 2), [0, 0, 0])
    with pytest.raises(ValueError, match='frame order'):
        frame_offsets(np.array([1, 0]), 2)


def test_greedy_match_takes_the_closest_free_box_of_the_frame():
    gt_xy = np.array([[0.0, 0.0], [1.5, 0.0], [0.0, 0.0]])
    start = frame_offsets(np.array([0, 0, 1]), 2)
    pred_xy = np.array([[1.0, 0.0],      # frame 0: closest is gt 1 (0.5 m)
                        [1.0, 0.0],      # gt 1 is taken: gt 0 (1 m)
                        [1.0, 0.0],      # both taken: a false positive
                        [2.0, 0.0]])     # frame 1: 2 m, not below the 2 m threshold
    frame = np.array([0, 0, 0, 1], np.int64)
    np.testing.assert_array_equal(greedy_match(frame, pred_xy, start, gt_xy, 2.0),
                                  [1, 0, -1, -1])
    # the order decides: the second prediction first takes gt 1
    np.testing.assert_array_equal(
        greedy_match(frame[:2], np.array([[0.2, 0.0], [1.0, 0.0]]), start, gt_xy, 2.0),
        [0, 1])
