"""The study's analyses (projects/synthtown_study/synthtown_study/analysis): on frames
built by hand as the metric builds them, on a tiny SynthTown world, and on the dump of a
randomly initialised checkpoint."""
import numpy as np
import pytest
import torch
from conftest import SMOKE_R18
from mmdet3d.registry import MODELS
from mmengine.config import Config
from mmengine.registry import init_default_scope

from asyncdepth_plugin.evaluation import FrameBoxes
from asyncdepth_plugin.synthetic import SynthTown, get_preset
from projects.synthtown_study.synthtown_study.analysis import (
    dump_frames,
    far_predictions,
    hidden_cars,
    nearest_predictions,
    reevaluate,
    score_ranking,
)
from projects.synthtown_study.synthtown_study.analysis.frames import (
    labelled_path,
    load_frames,
    save_frames,
)

CLASSES = ['car', 'pedestrian']
CAR, PED = 0, 1


def boxes(token, xy, labels, scores=None, num_pts=None):
    """FrameBoxes in the ego frame (as the metric builds them): 4 x 2 x 1.6 m boxes at
    the given xy centres, heading 0."""
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    n = len(xy)
    return FrameBoxes(token=token, centers=np.c_[xy, np.full(n, 0.8)],
                      sizes=np.tile([4.0, 2.0, 1.6], (n, 1)), yaws=np.zeros(n),
                      labels=labels, scores=scores, num_pts=num_pts)


def dump(tmp_path, name, gts, preds):
    path = str(tmp_path / f'{name}.pkl')
    save_frames(path, gts, preds, CLASSES)
    return f'{name}={path}'


# ---------------------------------------------------------------- far_predictions

@pytest.fixture
def far_case():
    gts = [boxes('a', [(40, 0), (0, 35), (28.5, 0), (-40, 0), (10, 0)],
                 [CAR, CAR, CAR, PED, CAR], num_pts=[5, 0, 5, 3, 9])]
    preds = [boxes('a', [(41, 0),        # on the evaluated far car
                         (0, 36),        # on the far car without a LiDAR point
                         (31, 0),        # 2.5 m from the car at 28.5 m
                         (-41, 0),       # on a pedestrian
                         (0, -45),       # on nothing
                         (40, 1),        # on the evaluated car, below the score threshold
                         (10, 0)],       # near: not counted
                   [CAR] * 7, scores=[0.9, 0.8, 0.7, 0.6, 0.5, 0.3, 0.9])]
    return gts, preds


def test_far_predictions_sorts_each_prediction_by_what_it_lies_on(far_case):
    counts = far_predictions.classify_far_predictions(*far_case, CLASSES)
    assert counts == dict(far_gt=2, far_gt_zero_pts=1, total=5, evaluated=1, zero_pts=1,
                          other_range=1, other_class=1, nothing=1)
    # the threshold decides which predictions count
    low = far_predictions.classify_far_predictions(*far_case, CLASSES, score_thr=0.0)
    assert low['total'] == 6 and low['evaluated'] == 2


def test_far_predictions_takes_the_first_category_that_applies():
    # a prediction between an evaluated car and a car without points counts as evaluated
    gts = [boxes('a', [(40, 0), (40, 3)], [CAR, CAR], num_pts=[4, 0])]
    preds = [boxes('a', [(40, 1.5)], [CAR], scores=[0.9])]
    counts = far_predictions.classify_far_predictions(gts, preds, CLASSES)
    assert counts['evaluated'] == 1 and counts['zero_pts'] == 0
    # a radius that reaches neither box: nothing
    counts = far_predictions.classify_far_predictions(gts, preds, CLASSES, radius=1.0)
    assert counts['nothing'] == 1


def test_far_predictions_main_prints_the_shares(far_case, tmp_path, capsys):
    arg = dump(tmp_path, 'base', *far_case)
    assert far_predictions.main([arg]) == 0
    line = capsys.readouterr().out.strip()
    assert line == ('base: far car GT 2, of which 1 without a LiDAR point; 5 far car '
                    'predictions >= 0.4: evaluated 20.0%, zero_pts 20.0%, other_range 20.0%, '
                    'other_class 20.0%, nothing 20.0%')


# ---------------------------------------------------------------- nearest_predictions

@pytest.fixture
def near_case():
    gts = [boxes('a', [(10, 0), (20, 0), (0, 55), (5, 5)], [PED, PED, PED, PED],
                 num_pts=[3, 3, 3, 0]),
           boxes('b', [(30, 0)], [PED], num_pts=[4])]
    preds = [boxes('a', [(10.3, 0), (21.5, 0), (5, 5), (20, 0)], [PED, PED, PED, CAR],
                   scores=[0.11, 0.10, 0.12, 0.9])]       # frame b: no predictions
    return gts, preds


def test_nearest_predictions_counts_evaluated_boxes_and_same_class_predictions(near_case):
    st = nearest_predictions.nearest_prediction_stats(*near_case, CLASSES, 'pedestrian')
    # the box at 55 m and the one without a point are left out; the car on (20, 0) does
    # not count for the pedestrian there; frame b has no prediction at all
    assert st['gt'] == 3 and st['preds'] == 3
    assert st['within_0.5'] == pytest.approx(1 / 3) and st['within_2'] == pytest.approx(2 / 3)
    assert st['within_4'] == pytest.approx(2 / 3)
    assert st['median_dist'] == pytest.approx(1.5)
    assert (st['score_p50'], st['score_max']) == pytest.approx((0.11, 0.12))


def test_nearest_predictions_main_prints_a_line_per_class(near_case, tmp_path, capsys):
    assert nearest_predictions.main([dump(tmp_path, 'lss', *near_case)]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[1] == ('lss pedestrian: 3 boxes, nearest prediction median 1.50 m '
                        '(<0.5 m 33 % <1 m 33 % <2 m 67 % <4 m 67 %); 3 predictions, '
                        'score p50 0.110 p99 0.120 max 0.120')
    assert lines[0].startswith('lss car: 0 boxes')


def test_a_dump_argument_needs_a_label_and_a_path():
    assert labelled_path('base=a=b.pkl') == ('base', 'a=b.pkl')
    for bad in ('base.pkl', '=base.pkl', 'base='):
        with pytest.raises(Exception, match='LABEL=PATH'):
            labelled_path(bad)


# ---------------------------------------------------------------- reevaluate

@pytest.fixture
def zero_point_case():
    # a car without a LiDAR point and one with; the better-scored prediction is on the first
    gts = [boxes('a', [(10, 0), (20, 0)], [CAR, CAR], num_pts=[0, 3])]
    preds = [boxes('a', [(10, 0), (20, 0)], [CAR, CAR], scores=[0.9, 0.8])]
    return dict(gts=gts, preds=preds, classes=CLASSES)


def test_reevaluate_min_gt_points_changes_the_counted_ground_truth(zero_point_case):
    default = reevaluate.reevaluate(zero_point_case, 1)
    every = reevaluate.reevaluate(zero_point_case, 0)
    assert default['num_gt']['0-30']['car'] == 1 and every['num_gt']['0-30']['car'] == 2
    # left out, the car without points makes its prediction a false positive ranked first
    assert every['mAP_class']['0-30']['car'] == pytest.approx(1.0)
    assert default['mAP_class']['0-30']['car'] < 0.9
    strict = reevaluate.reevaluate(zero_point_case, 4)
    assert strict['num_gt']['0-50']['car'] == 0


def test_reevaluate_main_prints_a_line_per_dump(zero_point_case, tmp_path, capsys):
    args = [dump(tmp_path, name, zero_point_case['gts'], zero_point_case['preds'])
            for name in ('base', 'ad')]
    assert reevaluate.main(['0'] + args) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert [ln.split(':')[0] for ln in lines] == ['min_gt_points=0 base', 'min_gt_points=0 ad']
    assert 'mAP 50.0' in lines[0] and 'car 0-30 100.0 (n=2)' in lines[0]
    assert 'pedestrian 0-50 0.0 (n=0)' in lines[0]


# ---------------------------------------------------------------- score_ranking

@pytest.fixture
def far_false_positives():
    """Four frames, each with a near car found (score 0.5); two with a confident far
    false positive (0.6) on nothing."""
    gts, preds = [], []
    for f in range(4):
        gts.append(boxes(f'f{f}', [(10 + f, 0)], [CAR], num_pts=[7]))
        xy, scores = [(10 + f, 0)], [0.5]
        if f < 2:
            xy.append((0, 40 + f))
            scores.append(0.6)
        preds.append(boxes(f'f{f}', xy, [CAR] * len(xy), scores=scores))
    return gts, preds


def test_damping_far_scores_raises_the_0_50_ap(far_false_positives):
    gts, preds = far_false_positives
    ap = score_ranking.damped_far_ap(gts, preds, CAR, alphas=(0.25, 1.0, 2.0))
    assert score_ranking.class_ap(gts, preds, CAR, 0, 30) == pytest.approx(100.0)
    assert ap[0.25] > 99                              # the far FPs now rank below every TP
    assert ap[1.0] < ap[0.25] - 10
    assert ap[2.0] == pytest.approx(ap[1.0])          # they ranked first already
    # within 30-50 m every prediction is far: one factor on all keeps the ranking
    assert score_ranking.class_ap(gts, preds, CAR, 30, 50, far_alpha=0.5) == \
        score_ranking.class_ap(gts, preds, CAR, 30, 50)


def test_ranking_stats_of_far_false_positives(far_false_positives):
    stats = score_ranking.ranking_stats(*far_false_positives, CAR)
    assert (stats['num_gt'], stats['num_gt_far']) == (4, 0)
    assert (stats['num_pred'], stats['num_pred_far']) == (6, 2)
    top1, top2, top4 = stats['top']
    assert (top1['k'], top1['far_share'], top1['precision_far']) == (1, 1.0, 0.0)
    assert np.isnan(top1['precision_near'])
    assert (top4['k'], top4['far_share'], top4['precision_near']) == (4, 0.5, 1.0)
    assert top4['score_at_k'] == pytest.approx(0.5)
    assert stats['scores']['far']['median'] == pytest.approx(0.6)
    assert np.isnan(stats['scores']['far']['tp_median'])
    assert stats['scores']['near']['tp_median'] == pytest.approx(0.5)
    assert np.isnan(stats['scores']['near']['fp_p90'])


def test_score_ranking_main_prints_the_report(far_false_positives, tmp_path, capsys):
    assert score_ranking.main([dump(tmp_path, 'base', *far_false_positives)]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0].startswith('base: car AP 0-30 100.0, 30-50 0.0, 0-50 42.9')
    assert lines[1].startswith('  0-50 with far scores x alpha: 0.25: 99.6,')
    assert lines[2] == '  4 cars (0 far), 6 predictions (2 far)'
    assert len(lines) == 8


# ---------------------------------------------------------------- hidden_cars

@pytest.fixture(scope='module')
def tiny_world():
    return SynthTown(0, get_preset('tiny'), 'ithaca365')


@pytest.fixture(scope='module')
def sightings(tiny_world):
    return hidden_cars.car_sightings(tiny_world, stride=3)


def test_hidden_cars_sightings_in_front_of_the_camera(sightings):
    s = sightings
    assert set(s) == set(hidden_cars.FIELDS)
    assert len(s['dist']) > 10
    assert (s['dist'] <= 60).all()
    # recorded points come from the rays that hit the car (less the dropout)
    assert (s['points'] <= s['lidar_rays']).all()
    near = s['dist'] < 30
    assert near.any() and (s['points'][near] > 0).all() and (s['pixels'][near] >= 10).all()
    # far cars are seen by fewer pixels than near ones
    assert np.median(s['pixels'][s['dist'] >= 30]) < np.median(s['pixels'][near])


def test_hidden_cars_stride_and_drives(tiny_world, sightings):
    half = hidden_cars.car_sightings(tiny_world, stride=6)
    rows = {tuple(r) for r in np.stack([sightings[f] for f in hidden_cars.FIELDS], 1)}
    rows_half = {tuple(r) for r in np.stack([half[f] for f in hidden_cars.FIELDS], 1)}
    assert rows_half < rows                 # every 6th keyframe is among every 3rd
    none = hidden_cars.car_sightings(tiny_world, stride=3, drives=[])
    assert all(len(v) == 0 for v in none.values())
    with pytest.raises(ValueError, match='no camera'):
        hidden_cars.car_sightings(tiny_world, camera='cam9')


def test_summarize_sightings_per_distance_bin():
    s = dict(dist=np.array([10.0, 35.0, 40.0, 45.0, 55.0]),
             lidar_rays=np.array([50, 2, 0, 6, 0]), points=np.array([30, 0, 0, 4, 0]),
             pixels=np.array([400, 12, 0, 30, 3]), parked=np.array([0, 1, 0, 1, 1]))
    near, far, farthest = hidden_cars.summarize_sightings(s)
    assert (near['cars'], near['zero_points'], near['lidar_hit']) == (1, 0.0, 0.0)
    assert near['with_points_pixels_10'] == 1.0
    assert far['cars'] == 3 and far['zero_points'] == pytest.approx(2 / 3)
    assert (far['lidar_hit'], far['pixels_1'], far['pixels_10'], far['parked']) == \
        (0.5, 0.5, 0.5, 0.5)
    assert far['with_points_pixels_10'] == 1.0
    assert farthest['zero_points'] == 1.0 and farthest['pixels_1'] == 1.0
    assert np.isnan(farthest['with_points_pixels_10'])
    line = hidden_cars.format_summary([far])[0]
    assert line.startswith('30-50 m: 3 cars; recorded 0 points 66.7%; of those: LiDAR rays '
                           'hitting them 50.0%')


# ---------------------------------------------------------------- dump_frames

def test_dump_frames_round_trip_of_a_random_checkpoint(tmp_path, capsys, monkeypatch):
    info = str(tmp_path / 'infos_test.pkl')
    opts = {'test_dataloader.dataset.info_file': info, 'test_evaluator.ann_file': info,
            'test_dataloader.dataset.num_samples': 3, 'model.test_cfg.score_thr': 0.0,
            'test_evaluator.camera_merge.score_thr': 0.0}
    init_default_scope('mmdet3d')
    torch.manual_seed(0)
    model = MODELS.build(Config.fromfile(SMOKE_R18).model)
    ckpt = str(tmp_path / 'random.pth')
    torch.save(dict(state_dict=model.state_dict()), ckpt)

    returned = []                       # what dump_frames returns to main, to compare
    real = dump_frames.dump_frames
    monkeypatch.setattr(dump_frames, 'dump_frames',
                        lambda *a, **k: returned.append(real(*a, **k)) or returned[-1])
    out = str(tmp_path / 'dump.pkl')
    argv = [SMOKE_R18, ckpt, '1', out, '--device', 'cpu'] + [f'{k}={v}'
                                                            for k, v in opts.items()]
    assert dump_frames.main(argv) == 0
    assert capsys.readouterr().out.strip().splitlines()[-1] == f'wrote {out} 3 frames'
    frames = returned[0]
    assert frames['classes'] == list(Config.fromfile(SMOKE_R18).classes)
    assert len(frames['gts']) == 3
    assert sum(len(p) for p in frames['preds']) > 0          # score threshold 0
    assert all(g.num_pts is not None for g in frames['gts'])

    loaded = load_frames(out)
    assert loaded['classes'] == frames['classes']
    for key in ('gts', 'preds'):
        assert [f.token for f in loaded[key]] == [f.token for f in frames[key]]
        for a, b in zip(loaded[key], frames[key]):
            np.testing.assert_array_equal(a.centers, b.centers)
            np.testing.assert_array_equal(a.labels, b.labels)
    for a, b in zip(loaded['preds'], frames['preds']):
        np.testing.assert_array_equal(a.scores, b.scores)
    # the dump evaluates as the metric would: ground truth with a point, within 50 m
    res = reevaluate.reevaluate(loaded, 1)
    assert sum(res['num_gt']['0-50'].values()) == sum(
        int(((g.num_pts >= 1) & (g.ego_dist() < 50)).sum()) for g in loaded['gts'])
    with pytest.raises(ValueError, match='stride'):
        real(SMOKE_R18, ckpt, stride=0)
