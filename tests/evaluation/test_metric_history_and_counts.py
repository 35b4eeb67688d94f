"""The metric's point-count protocol (the authors' 'annotation' rule against the converter's
counts), its evaluation by available history, and its frame dump, on hand-built infos."""
import json

import mmengine
import numpy as np
import pytest
import torch
from mmdet3d.registry import METRICS
from mmdet3d.structures import LiDARInstance3DBoxes

from asyncdepth_plugin.evaluation.bootstrap import paired_bootstrap_gain
from asyncdepth_plugin.evaluation.frame_dump import load_frame_dump

# per frame: how many past traversals its info lists, and its scene
HISTORY = [0, 0, 1, 2, 3, 5]
SCENES = ['a', 'a', 'b', 'b', 'c', 'c']


def _write_infos(path, source='annotation'):
    frames = []
    for k, n_past in enumerate(HISTORY):
        inst = [dict(bbox_3d=[10.0 + k, 1.0, -1.8, 4.0, 1.8, 1.5, 0.2], bbox_label_3d=0,
                     num_lidar_pts=20, num_lidar_pts_source=source),
                # a car no LiDAR point hits (a count of the keyframe sweep, or the table's)
                dict(bbox_3d=[-20.0, 5.0, -1.8, 4.0, 1.8, 1.5, 0.0], bbox_label_3d=0,
                     num_lidar_pts=0, num_lidar_pts_source=source)]
        frames.append(dict(sample_idx=k, token=f'frame-{k}', scene=SCENES[k],
                           lidar_points=dict(lidar2ego=np.eye(4).tolist()), instances=inst,
                           past_traversals=[dict(scene=f'old{j}', frames=[])
                                            for j in range(n_past)]))
    mmengine.dump(dict(metainfo=dict(classes=['car']), data_list=frames), path)
    return frames


def _predict(frames, found):
    """LiDAR-frame predictions: the first car exactly, the hidden one where ``found``."""
    out = []
    for f in frames:
        boxes = [f['instances'][0]['bbox_3d']]
        if found(f):
            boxes.append(f['instances'][1]['bbox_3d'])
        out.append(dict(sample_idx=f['sample_idx'], token=f['token'], pred_instances_3d=dict(
            bboxes_3d=LiDARInstance3DBoxes(torch.tensor(boxes, dtype=torch.float32)),
            scores_3d=torch.linspace(0.9, 0.8, len(boxes)),
            labels_3d=torch.zeros(len(boxes), dtype=torch.long))))
    return out


def _evaluate(tmp_path, name, frames, samples, **kw):
    metric = METRICS.build(dict(type='AsyncDepthDetMetric', ann_file=str(tmp_path / 'i.pkl'),
                                output_dir=str(tmp_path / name), plot_curves=False, **kw))
    metric.dataset_meta = dict(classes=('car',))
    metric.process({}, samples)
    return metric.evaluate(size=len(samples))


@pytest.mark.parametrize('source', ['annotation', 'keyframe sweep'])
def test_the_authors_protocol_filters_only_counts_of_the_tables(tmp_path, source):
    frames = _write_infos(str(tmp_path / 'i.pkl'), source)
    samples = _predict(frames, found=lambda f: False)     # the hidden cars never found
    authors = _evaluate(tmp_path, 'a', frames, samples)   # the default
    counted = _evaluate(tmp_path, 'c', frames, samples, gt_point_counts='counted')
    # counted: the 0-point car is left out, every evaluated car found -> AP 1
    assert counted['AsyncDepth/mAP'] == pytest.approx(1.0)
    if source == 'annotation':      # a table's 0 filters under both rules
        assert authors['AsyncDepth/mAP'] == pytest.approx(1.0)
    else:                           # the converter's count: the authors evaluate the car
        assert authors['AsyncDepth/mAP'] < 0.7
    with pytest.raises(ValueError, match='gt_point_counts'):
        METRICS.build(dict(type='AsyncDepthDetMetric', gt_point_counts='lidar'))


def test_frames_are_scored_per_history_bucket(tmp_path):
    frames = _write_infos(str(tmp_path / 'i.pkl'), 'keyframe sweep')
    # the hidden car is found only where the frame has two or more past traversals
    samples = _predict(frames, found=lambda f: len(f['past_traversals']) >= 2)
    out = _evaluate(tmp_path, 'h', frames, samples, history_buckets=(0, 1, 2))
    res = json.load(open(tmp_path / 'h' / 'metrics.json'))
    by = res['by_history']
    assert list(by) == ['0', '1', '2+']
    assert [by[b]['num_frames'] for b in by] == [2, 1, 3]
    assert by['2+']['mAP'] == pytest.approx(1.0)
    assert by['0']['mAP'] < 0.7 and by['1']['mAP'] == pytest.approx(by['0']['mAP'])
    assert by['0']['num_gt'] == {'car': 4}
    assert out['AsyncDepth/mAP_hist2+'] == pytest.approx(1.0)
    assert by['0']['mAP'] < out['AsyncDepth/mAP'] < 1.0     # all frames: in between
    # an empty bucket is reported empty, not scored
    _evaluate(tmp_path, 'h2', frames, samples, history_buckets=(0, 4, 10))
    by = json.load(open(tmp_path / 'h2' / 'metrics.json'))['by_history']
    assert by['10+'] == dict(num_frames=0, mAP=None, DS=None, AP={}, num_gt={})
    for bad in [(1, 2), (0, 2, 2), ('x',)]:
        with pytest.raises(ValueError, match='history_buckets'):
            METRICS.build(dict(type='AsyncDepthDetMetric', history_buckets=bad))


def test_the_frame_dump_holds_what_was_scored(tmp_path):
    frames = _write_infos(str(tmp_path / 'i.pkl'), 'keyframe sweep')
    base = _predict(frames, found=lambda f: False)
    better = _predict(frames, found=lambda f: True)
    _evaluate(tmp_path, 'b', frames, base, save_frames=True)
    _evaluate(tmp_path, 'o', frames, better, save_frames=True)
    db, do = (load_frame_dump(str(tmp_path / n / 'frames.npz')) for n in 'bo')
    assert db['scenes'] == SCENES and db['num_past'].tolist() == HISTORY
    assert db['classes'] == ['car'] and len(db['gts']) == 6
    assert [len(p) for p in db['preds']] == [1] * 6 and [len(p) for p in do['preds']] == [2] * 6
    # under the authors' rule the sweep's counts are unknown (-1): the hidden car is kept
    assert db['gts'][0].num_pts.tolist() == [-1, -1]
    res = paired_bootstrap_gain(db['gts'], db['preds'], do['preds'], db['classes'],
                                db['scenes'], num_resamples=100)
    assert res['gain'] > 0 and res['low'] > 0 and res['num_groups'] == 3
    with pytest.raises(FileNotFoundError, match='save_frames'):
        load_frame_dump(str(tmp_path / 'nothing.npz'))
    (tmp_path / 'bad.npz').write_bytes(b'not a zip')
    with pytest.raises(ValueError, match='not a frame dump'):
        load_frame_dump(str(tmp_path / 'bad.npz'))
