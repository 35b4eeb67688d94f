"""The evaluation core on hand-built cases with known answers, and against the devkit."""
import numpy as np
import pytest
from nuscenes.eval.common.data_classes import EvalBox, EvalBoxes
from nuscenes.eval.common.utils import center_distance
from nuscenes.eval.detection.algo import accumulate, calc_ap, calc_tp
from pyquaternion import Quaternion

from asyncdepth_plugin.evaluation import FrameBoxes, accumulate_class, evaluate_detections
from asyncdepth_plugin.evaluation.detection_eval import class_arrays

CLASSES = ('car', 'pedestrian')


def frame(token, boxes, scores=None, num_pts=None):
    """boxes: rows of (x, y, z, l, w, h, yaw, label)."""
    b = np.asarray(boxes, dtype=float).reshape(-1, 8)
    return FrameBoxes(token=token, centers=b[:, :3], sizes=b[:, 3:6], yaws=b[:, 6],
                      labels=b[:, 7].astype(int), scores=scores, num_pts=num_pts)


CAR = [10.0, 5.0, 0.0, 4.0, 2.0, 1.5, 0.3, 0]
PED = [8.0, -3.0, 0.0, 0.8, 0.7, 1.7, 1.0, 1]


def test_perfect_predictions():
    gt = [frame('a', [CAR, PED]), frame('b', [CAR])]
    pred = [frame('a', [CAR, PED], scores=[0.9, 0.8]), frame('b', [CAR], scores=[0.7])]
    res = evaluate_detections(gt, pred, CLASSES)
    for cls in CLASSES:
        assert res['AP']['0-50'][cls] == pytest.approx({0.5: 1.0, 1.0: 1.0, 2.0: 1.0, 4.0: 1.0})
        assert res['TP']['0-50'][cls] == {'ATE': 0.0, 'ASE': 0.0, 'AOE': 0.0}
    assert res['mAP']['0-50'] == pytest.approx(1.0)
    assert res['DS']['0-50'] == pytest.approx(1.0)


def test_shifted_box_matches_only_at_two_and_four_metres():
    moved = list(CAR)
    moved[0] += 0.9
    moved[1] += 1.2  # 1.5 m in xy
    res = evaluate_detections([frame('a', [CAR])], [frame('a', [moved], scores=[0.8])],
                              ('car', ))
    assert res['AP']['0-50']['car'] == pytest.approx({0.5: 0.0, 1.0: 0.0, 2.0: 1.0, 4.0: 1.0})
    assert res['TP']['0-50']['car']['ATE'] == pytest.approx(1.5)
    assert res['mAP_class']['0-50']['car'] == pytest.approx(0.5)


def test_scaled_box_gives_known_ase():
    half = list(CAR)
    half[3] = 2.0  # l 4 -> 2: aligned IoU = (2*2*1.5) / (4*2*1.5) = 0.5
    res = evaluate_detections([frame('a', [CAR])], [frame('a', [half], scores=[0.8])],
                              ('car', ))
    assert res['TP']['0-50']['car']['ASE'] == pytest.approx(0.5)
    assert res['TP']['0-50']['car']['ATE'] == pytest.approx(0.0)


@pytest.mark.parametrize('gt_yaw,pred_yaw,expected', [
    (0.3, 0.8, 0.5),
    (3.1, -3.1, 2 * np.pi - 6.2),  # across the +-pi seam
    (0.0, np.pi, np.pi),
])
def test_rotated_box_gives_known_aoe(gt_yaw, pred_yaw, expected):
    g, p = list(CAR), list(CAR)
    g[6], p[6] = gt_yaw, pred_yaw
    res = evaluate_detections([frame('a', [g])], [frame('a', [p], scores=[0.8])], ('car', ))
    assert res['TP']['0-50']['car']['AOE'] == pytest.approx(expected)


def test_false_positive_with_higher_score():
    fp = list(CAR)
    fp[1] += 20.0
    res = evaluate_detections([frame('a', [CAR])],
                              [frame('a', [fp, CAR], scores=[0.9, 0.5])], ('car', ))
    # Sorted: FP then TP -> precision 0.5 at recall 1, i.e. p(r) = r / 2 after
    # interpolation. AP = mean over r = 0.11..1.00 of max(r/2 - 0.1, 0) / 0.9
    #    = (sum_{k=21}^{100} (k/200 - 0.1)) / 90 / 0.9 = 16.2 / 81 = 0.2
    assert res['AP']['0-50']['car'][2.0] == pytest.approx(0.2)
    # The same FP with a LOWER score: recall 1 is reached at precision 1, and the FP after
    # it only lowers the last of the 101 points (np.interp takes the last sample at the
    # repeated recall 1.0, precision 0.5): AP = (89 * 0.9 + 0.4) / (90 * 0.9).
    res = evaluate_detections([frame('a', [CAR])],
                              [frame('a', [fp, CAR], scores=[0.4, 0.5])], ('car', ))
    assert res['AP']['0-50']['car'][2.0] == pytest.approx(80.5 / 81)


def at(x, label=0):
    box = list(CAR)
    box[0], box[1], box[7] = x, 0.0, label
    return box


def test_range_buckets_filter_ground_truth_and_predictions():
    gt = [frame('a', [at(20.0), at(40.0), at(30.5)])]
    pred = [frame('a', [at(20.0), at(40.0), at(29.9)], scores=[0.9, 0.8, 0.7])]
    res = evaluate_detections(gt, pred, ('car', ))
    assert res['num_gt']['0-30']['car'] == 1 and res['num_pred']['0-30']['car'] == 2
    assert res['num_gt']['30-50']['car'] == 2 and res['num_pred']['30-50']['car'] == 1
    assert res['num_gt']['0-50']['car'] == 3 and res['num_pred']['0-50']['car'] == 3
    # 29.9 is a FP in [0,30) (its GT at 30.5 is filtered out), the GT at 30.5 is missed in
    # [30,50); on [0,50) all three match within 2 m.
    assert res['AP']['0-50']['car'][2.0] == pytest.approx(1.0)
    assert res['AP']['0-30']['car'][2.0] < 1.0
    assert res['AP']['30-50']['car'][2.0] < 1.0
    # 30 m exactly belongs to [30, 50), not to [0, 30)
    res = evaluate_detections([frame('b', [at(30.0)])], [], ('car', ))
    assert res['num_gt']['0-30']['car'] == 0 and res['num_gt']['30-50']['car'] == 1


def test_ego_position_sets_the_range():
    box = at(40.0)
    g = frame('a', [box])
    g.ego_xy = np.array([30.0, 0.0])  # the box is 10 m from this ego
    res = evaluate_detections([g], [], ('car', ))
    assert res['num_gt']['0-30']['car'] == 1


def test_empty_class_zero_as_the_paper_or_nan():
    gt, pred = [frame('a', [CAR])], [frame('a', [CAR], scores=[0.9])]
    zero = evaluate_detections(gt, pred, CLASSES)
    assert zero['AP']['0-50']['pedestrian'][2.0] == 0.0
    assert zero['TP']['0-50']['pedestrian'] == {'ATE': 1.0, 'ASE': 1.0, 'AOE': 1.0}
    assert zero['mAP']['0-50'] == pytest.approx(0.5)
    assert zero['mTP']['0-50']['ATE'] == pytest.approx(0.5)
    nan = evaluate_detections(gt, pred, CLASSES, empty_class='nan')
    assert np.isnan(nan['AP']['0-50']['pedestrian'][2.0])
    assert nan['mAP']['0-50'] == pytest.approx(1.0) and nan['mTP']['0-50']['ATE'] == 0.0
    assert nan['DS']['0-50'] == pytest.approx(1.0)


def test_ground_truth_without_lidar_points_is_not_evaluated():
    far = at(15.0)
    gt = [frame('a', [CAR, far], num_pts=[12, 0])]
    res = evaluate_detections(gt, [frame('a', [CAR], scores=[0.9])], ('car', ))
    assert res['num_gt']['0-50']['car'] == 1
    assert res['AP']['0-50']['car'][0.5] == pytest.approx(1.0)


def test_detection_score_formula():
    moved = list(CAR)
    moved[0] += 1.5
    res = evaluate_detections([frame('a', [CAR])], [frame('a', [moved], scores=[0.8])],
                              ('car', ))
    m = res['main']
    expected = (3 * m['mAP'] + (1 - min(1, m['ATE'])) + (1 - m['ASE']) + (1 - m['AOE'])) / 6
    assert m['DS'] == pytest.approx(expected)
    assert m['DS'] == pytest.approx((3 * 0.5 + (1 - 1.0) + 1 + 1) / 6)  # ATE 1.5 -> clipped


def test_bad_input_is_rejected_with_the_frame_named():
    with pytest.raises(ValueError, match="frame 'x'"):
        FrameBoxes('x', centers=[[0, 0, 0]], sizes=[[1, 1, 0]], yaws=[0], labels=[0])
    with pytest.raises(ValueError, match="'zz'"):
        evaluate_detections([frame('a', [CAR])], [frame('zz', [CAR], scores=[1.0])], ('car', ))


# ---------------------------------------------------------------- agreement with the devkit
class _Box(EvalBox):
    """Minimal EvalBox for the devkit's accumulate (reference only)."""

    def __init__(self, detection_name='', detection_score=-1.0, **kwargs):
        super().__init__(**kwargs)
        self.detection_name = detection_name
        self.detection_score = detection_score
        self.attribute_name = ''

    def serialize(self):
        return {}

    @classmethod
    def deserialize(cls, content):
        return cls()


def _to_devkit(frames, with_score):
    boxes = EvalBoxes()
    for f in frames:
        items = []
        for i in range(len(f)):
            q = Quaternion(axis=[0, 0, 1], angle=float(f.yaws[i]))
            items.append(_Box(sample_token=f.token, translation=tuple(f.centers[i]),
                              size=tuple(f.sizes[i]), rotation=tuple(q.elements),
                              velocity=(np.nan, np.nan),
                              detection_name=CLASSES[f.labels[i]],
                              detection_score=float(f.scores[i]) if with_score else -1.0))
        boxes.add_boxes(f.token, items)
    return boxes


def _random_case(rng, num_frames=12):
    gts, preds = [], []
    for k in range(num_frames):
        n = rng.integers(0, 8)
        g = np.column_stack([rng.uniform(-40, 40, (n, 2)), rng.uniform(-1, 1, n),
                             rng.uniform(0.5, 5, (n, 3)), rng.uniform(-np.pi, np.pi, n),
                             rng.integers(0, 2, n)])
        keep = rng.random(n) < 0.8
        p = g[keep].copy()
        p[:, :2] += rng.normal(0, 1.2, (len(p), 2))
        p[:, 3:6] *= rng.uniform(0.7, 1.3, (len(p), 3))
        p[:, 6] += rng.normal(0, 0.5, len(p))
        m = rng.integers(0, 5)
        extra = np.column_stack([rng.uniform(-40, 40, (m, 2)), np.zeros(m),
                                 rng.uniform(0.5, 5, (m, 3)), np.zeros(m),
                                 rng.integers(0, 2, m)])
        p = np.concatenate([p, extra])
        # a few exactly tied scores exercise the devkit's tie order
        scores = np.round(rng.random(len(p)), 1)
        gts.append(frame(f't{k}', g))
        preds.append(frame(f't{k}', p, scores=scores))
    return gts, preds


@pytest.mark.parametrize('seed', [0, 1, 2])
def test_agrees_with_nuscenes_devkit(seed):
    gts, preds = _random_case(np.random.default_rng(seed))
    gt_dev, pred_dev = _to_devkit(gts, False), _to_devkit(preds, True)
    for c, cls in enumerate(CLASSES):
        gt_c = class_arrays(gts, c, 0, np.inf, is_gt=True)
        pred_c = class_arrays(preds, c, 0, np.inf, is_gt=False)
        for th in (0.5, 1.0, 2.0, 4.0):
            ref = accumulate(gt_dev, pred_dev, cls, center_distance, th)
            ours = accumulate_class(gt_c, pred_c, th)
            for key in ('recall', 'precision', 'confidence', 'trans_err', 'scale_err',
                        'orient_err'):
                np.testing.assert_allclose(getattr(ours, key), getattr(ref, key),
                                           atol=1e-6, err_msg=f'{cls} {th} {key}')
            assert calc_ap(ours, 0.1, 0.1) == pytest.approx(calc_ap(ref, 0.1, 0.1), abs=1e-6)
            for key in ('trans_err', 'scale_err', 'orient_err'):
                assert calc_tp(ours, 0.1, key) == pytest.approx(calc_tp(ref, 0.1, key),
                                                                abs=1e-6)
