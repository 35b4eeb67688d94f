"""Class-aware BEV NMS on hand-built boxes: circle NMS by squared centre distance (as
mmdet3d's numba circle_nms), rotated NMS on footprints scaled per class."""
import numpy as np
import torch

from asyncdepth_plugin.ops import circle_nms, scaled_rotate_nms


def test_circle_nms_drops_centres_within_the_radius_of_a_better_kept_box():
    centers = torch.tensor([[0.0, 0.0], [1.5, 0.0], [2.5, 0.0], [10.0, 0.0]])
    scores = torch.tensor([0.9, 0.8, 0.7, 0.6])
    # 1.5^2 = 2.25 <= 4: suppressed by box 0; 2.5^2 = 6.25 > 4: kept (box 1 was dropped,
    # so it suppresses nothing)
    assert circle_nms(centers, scores, 4.0).tolist() == [0, 2, 3]
    assert circle_nms(centers, scores, 0.9).tolist() == [0, 1, 2, 3]   # 1 m apart: > 0.9
    assert circle_nms(centers, scores, 4.0, post_max_size=2).tolist() == [0, 2]
    assert circle_nms(centers[[3, 1, 0]], scores[[3, 1, 0]], 4.0).tolist() == [2, 0]
    assert circle_nms(centers[:0], scores[:0], 4.0).numel() == 0


def test_circle_nms_equals_mmdet3ds_on_random_boxes():
    from mmdet3d.models.layers import circle_nms as reference
    rng = np.random.default_rng(0)
    for n in (1, 7, 60):
        centers = rng.uniform(-6, 6, (n, 2)).astype(np.float32)
        scores = rng.permutation(n).astype(np.float32) / n + 0.01   # no ties
        dets = np.concatenate([centers, scores[:, None]], 1)
        ours = circle_nms(torch.from_numpy(centers), torch.from_numpy(scores), 4.0,
                          post_max_size=83)
        assert ours.tolist() == list(reference(dets, 4.0, post_max_size=83))


def _bev(centers, size):
    c = torch.tensor(centers, dtype=torch.float32)
    return torch.cat([c, torch.full((len(c), 2), size), torch.zeros(len(c), 1)], 1)


def test_scaled_rotate_nms_suppresses_what_overlaps_only_at_the_scaled_size():
    # two 0.6 m boxes 0.8 m apart: no overlap at their size; x 2.5 (1.5 m): IoU
    # 1.05 / 3.45 = 0.30 > 0.2
    bev = _bev([[0.0, 0.0], [0.8, 0.0]], 0.6)
    scores = torch.tensor([0.9, 0.8])
    one = torch.zeros(2, dtype=torch.long)
    assert scaled_rotate_nms(bev, scores, one, [1.0], 0.2).tolist() == [0, 1]
    assert scaled_rotate_nms(bev, scores, one, [2.5], 0.2).tolist() == [0]
    # per class within a task: only class 1 is scaled
    mixed = torch.tensor([0, 1])
    assert sorted(scaled_rotate_nms(bev, scores, mixed, [1.0, 2.5], 0.2).tolist()) == [0, 1]
    pair = torch.ones(2, dtype=torch.long)
    assert scaled_rotate_nms(bev, scores, pair, [1.0, 2.5], 0.2).tolist() == [0]
    assert torch.equal(bev, _bev([[0.0, 0.0], [0.8, 0.0]], 0.6))      # inputs unchanged
