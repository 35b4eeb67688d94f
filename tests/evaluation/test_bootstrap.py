"""The paired bootstrap interval of an mAP gain, on hand-built frames."""
import numpy as np
import pytest

from asyncdepth_plugin.evaluation import FrameBoxes, evaluate_detections
from asyncdepth_plugin.evaluation.bootstrap import (
    matched_flags,
    paired_bootstrap_gain,
    weighted_map,
)

CLASSES = ['car', 'pedestrian']
THS = (0.5, 1.0, 2.0, 4.0)


def _frames(num_frames=24, seed=0):
    rng = np.random.default_rng(seed)
    gts = []
    for f in range(num_frames):
        n = int(rng.integers(1, 6))
        gts.append(FrameBoxes(token=f'f{f}', centers=np.c_[rng.uniform(-45, 45, (n, 2)),
                                                           np.zeros(n)],
                              sizes=np.tile([4.0, 2.0, 1.5], (n, 1)),
                              yaws=rng.uniform(-3, 3, n), labels=rng.integers(0, 2, n),
                              num_pts=rng.integers(0, 30, n)))
    return gts


def _detector(gts, noise, seed, miss=0.2, false=2, skill=None):
    """Predictions near the ground truth (centre error ~ ``noise`` m, the share ``miss``
    missed) plus ``false`` false positives per frame; ``skill`` (F,) scales the noise
    per frame."""
    rng = np.random.default_rng(seed)
    out = []
    for f, g in enumerate(gts):
        s = noise * (1.0 if skill is None else skill[f])
        keep = rng.random(len(g)) > miss
        n_fp = false
        c = np.r_[g.centers[keep] + np.c_[rng.normal(0, s, (keep.sum(), 2)),
                                          np.zeros(keep.sum())],
                  np.c_[rng.uniform(-45, 45, (n_fp, 2)), np.zeros(n_fp)]]
        labels = np.r_[g.labels[keep], rng.integers(0, 2, n_fp)]
        scores = np.r_[rng.uniform(0.4, 1.0, keep.sum()), rng.uniform(0.0, 0.6, n_fp)]
        out.append(FrameBoxes(token=g.token, centers=c, sizes=np.tile([4.0, 2.0, 1.5],
                                                                       (len(c), 1)),
                              yaws=np.zeros(len(c)), labels=labels, scores=scores))
    return out


def test_unit_weights_give_the_metric_s_map():
    gts = _frames()
    preds = _detector(gts, 0.8, seed=1)
    want = evaluate_detections(gts, preds, CLASSES, with_curves=False)['mAP']['0-50']
    flags = matched_flags(gts, preds, 2, THS, 0.0, 50.0)
    got = weighted_map(flags, np.ones(len(gts), np.int64), 2, THS)
    assert got == pytest.approx(want, abs=1e-12)
    assert 0.05 < want < 0.95                   # a non-trivial score


def test_a_frame_drawn_twice_counts_as_two_copies_of_it():
    gts = _frames(seed=3)
    preds = _detector(gts, 0.8, seed=4)
    w = np.random.default_rng(5).integers(0, 3, len(gts))
    copies_g, copies_p = [], []
    for f, k in enumerate(w):
        for j in range(k):
            for src, dst in ((gts[f], copies_g), (preds[f], copies_p)):
                dst.append(FrameBoxes(token=f'{src.token}#{j}', centers=src.centers,
                                      sizes=src.sizes, yaws=src.yaws, labels=src.labels,
                                      scores=src.scores, num_pts=src.num_pts))
    want = evaluate_detections(copies_g, copies_p, CLASSES, with_curves=False)['mAP']['0-50']
    got = weighted_map(matched_flags(gts, preds, 2, THS, 0.0, 50.0), w, 2, THS)
    assert got == pytest.approx(want, abs=1e-12)


def test_identical_models_give_an_interval_around_zero():
    gts = _frames()
    preds = _detector(gts, 0.8, seed=1)
    res = paired_bootstrap_gain(gts, preds, preds, CLASSES, [g.token[:2] for g in gts],
                                num_resamples=200, seed=0)
    assert res['gain'] == 0.0 and res['low'] <= 0.0 <= res['high']
    assert res['num_groups'] == len({g.token[:2] for g in gts})


def test_a_model_better_on_every_scene_gives_an_interval_above_zero():
    gts = _frames(num_frames=30)
    scenes = [f's{i // 3}' for i in range(len(gts))]        # 10 scenes of 3 frames
    base = _detector(gts, 1.2, seed=1)
    better = _detector(gts, 0.2, seed=1)        # same draws, 6x smaller centre errors
    res = paired_bootstrap_gain(gts, base, better, CLASSES, scenes, num_resamples=300,
                                seed=0)
    assert res['gain'] > 0 and res['low'] > 0 and res['high'] >= res['gain'] >= res['low']
    # the other way round: below zero, the same width
    rev = paired_bootstrap_gain(gts, better, base, CLASSES, scenes, num_resamples=300,
                                seed=0)
    assert rev['high'] < 0
    assert rev['high'] - rev['low'] == pytest.approx(res['high'] - res['low'], abs=1e-9)


def test_mixed_gains_give_an_interval_that_straddles_zero():
    gts = _frames(num_frames=40, seed=7)
    scenes = [f's{i // 4}' for i in range(len(gts))]
    # better on half the scenes, worse on the other half
    skill = np.array([0.3 if (i // 4) % 2 else 2.5 for i in range(len(gts))])
    base = _detector(gts, 1.0, seed=2)
    other = _detector(gts, 1.0, seed=2, skill=skill)
    res = paired_bootstrap_gain(gts, base, other, CLASSES, scenes, num_resamples=300, seed=1)
    assert res['low'] < res['gain'] < res['high']
    assert res['low'] < 0 < res['high'], res


def test_the_resampling_is_seeded_and_checks_its_input():
    gts = _frames()
    a, b = _detector(gts, 1.0, seed=1), _detector(gts, 0.5, seed=2)
    scenes = [f's{i % 5}' for i in range(len(gts))]
    r1 = paired_bootstrap_gain(gts, a, b, CLASSES, scenes, num_resamples=50, seed=3)
    r2 = paired_bootstrap_gain(gts, a, b, CLASSES, scenes, num_resamples=50, seed=3)
    r3 = paired_bootstrap_gain(gts, a, b, CLASSES, scenes, num_resamples=50, seed=4)
    assert (r1['low'], r1['high']) == (r2['low'], r2['high']) != (r3['low'], r3['high'])
    with pytest.raises(ValueError, match='group labels'):
        paired_bootstrap_gain(gts, a, b, CLASSES, scenes[:-1])
    with pytest.raises(ValueError, match='at least 2 groups'):
        paired_bootstrap_gain(gts, a, b, CLASSES, ['one'] * len(gts))
