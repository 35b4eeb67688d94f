"""The registered metric end to end: monocular and LiDAR-frame predictions, the info
file's labels, frames matched by token, bad input named."""
import json

import mmengine
import numpy as np
import pytest
import torch
from conftest import cam2ego_of, rot_z
from mmdet3d.registry import METRICS
from mmdet3d.structures import Box3DMode, CameraInstance3DBoxes, LiDARInstance3DBoxes
from PIL import Image

from asyncdepth_plugin.evaluation import asyncdepth_metric as metric_module


def _write_infos(path, cam2ego_front):
    lidar2ego = np.eye(4)
    lidar2ego[:3, :3] = rot_z(np.pi)
    lidar2ego[:3, 3] = [1.0, 0.0, 1.8]
    lidar2cam = np.linalg.inv(cam2ego_front) @ lidar2ego
    cam = dict(cam2img=[[500.0, 0, 320], [0, 500.0, 240], [0, 0, 1]],
               lidar2cam=lidar2cam.tolist(), height=480, width=640)
    # boxes in the LiDAR frame (x points backwards in ego): ego x = 1 - lidar x
    frames = []
    for k in range(2):
        inst = [dict(bbox_3d=[-10.0 - 5 * k, 1.0, -1.8, 4.0, 1.8, 1.5, 0.2], bbox_label_3d=0,
                     num_lidar_pts=30),
                dict(bbox_3d=[-40.0, -2.0, -1.8, 0.8, 0.7, 1.7, 1.0], bbox_label_3d=1,
                     num_lidar_pts=4),
                dict(bbox_3d=[20.0, 0.0, -1.8, 4.0, 1.8, 1.5, 0.0], bbox_label_3d=0,
                     num_lidar_pts=50),  # behind the ego: not in the front camera
                dict(bbox_3d=[-12.0, 8.0, -1.8, 4.0, 1.8, 1.5, 0.0], bbox_label_3d=-1,
                     num_lidar_pts=50)]  # a class that is not evaluated
        frames.append(dict(sample_idx=k, token=f'frame-{k}',
                           lidar_points=dict(lidar2ego=lidar2ego.tolist()),
                           images=dict(CAM_FRONT=cam), instances=inst))
    mmengine.dump(dict(metainfo=dict(classes=['car', 'pedestrian']), data_list=frames), path)
    return frames, lidar2ego, lidar2cam


def test_metric_mono_and_lidar_predictions(tmp_path):
    front = cam2ego_of(0.0, t=(1.5, 0.0, 1.6))
    ann = str(tmp_path / 'infos.pkl')
    frames, lidar2ego, lidar2cam = _write_infos(ann, front)
    metric = METRICS.build(dict(type='AsyncDepthDetMetric', ann_file=ann,
                                output_dir=str(tmp_path / 'eval'), visible_camera='CAM_FRONT'))
    metric.dataset_meta = dict(classes=('car', 'pedestrian'))
    samples = []
    for f in frames:
        gt = np.array([i['bbox_3d'] for i in f['instances'] if i['bbox_label_3d'] >= 0])
        labels = [i['bbox_label_3d'] for i in f['instances'] if i['bbox_label_3d'] >= 0]
        lidar_boxes = LiDARInstance3DBoxes(torch.tensor(gt, dtype=torch.float32))
        cam_boxes = lidar_boxes.convert_to(Box3DMode.CAM, correct_yaw=True,
                                           rt_mat=torch.tensor(lidar2cam, dtype=torch.float32))
        samples.append(dict(sample_idx=f['sample_idx'], lidar2cam=lidar2cam.tolist(),
                            pred_instances_3d=dict(
                                bboxes_3d=cam_boxes,
                                scores_3d=torch.tensor([0.9, 0.8, 0.7]),
                                labels_3d=torch.tensor(labels))))
    metric.process({}, samples)
    out = metric.evaluate(size=len(samples))
    # the box behind the ego is filtered out of GT and predictions alike (not visible in
    # CAM_FRONT); the two visible ones are perfect -> AP 1 in 0-50 for both classes
    assert out['AsyncDepth/mAP'] == pytest.approx(1.0)
    assert out['AsyncDepth/ATE'] == pytest.approx(0.0, abs=1e-4)
    assert out['AsyncDepth/car_AP_0-30'] == pytest.approx(1.0)
    assert out['AsyncDepth/pedestrian_AP_30-50'] == pytest.approx(1.0)
    res = json.load(open(tmp_path / 'eval' / 'metrics.json'))
    assert res['num_gt']['0-50'] == {'car': 2, 'pedestrian': 2}
    md = (tmp_path / 'eval' / 'metrics.md').read_text()
    assert '| Method | mAP | car 0-30 | car 30-50 | car 0-50 | pedestrian 0-30' in md
    png = Image.open(tmp_path / 'eval' / 'pr_car_0-50.png')
    assert png.size[0] > 100

    # the same frames predicted in the LiDAR frame (a multi-view detector), no FOV filter:
    # now the box behind counts; predict it 1.5 m off -> car AP at 0.5/1 m drops
    metric = METRICS.build(dict(type='AsyncDepthDetMetric', ann_file=ann, plot_curves=False,
                                output_dir=str(tmp_path / 'eval2')))
    metric.dataset_meta = dict(classes=('car', 'pedestrian'))
    samples = []
    for f in frames:
        gt = np.array([i['bbox_3d'] for i in f['instances'] if i['bbox_label_3d'] >= 0])
        gt[2, 0] += 1.5
        samples.append(dict(sample_idx=f['sample_idx'], pred_instances_3d=dict(
            bboxes_3d=LiDARInstance3DBoxes(torch.tensor(gt, dtype=torch.float32)),
            scores_3d=torch.tensor([0.9, 0.8, 0.7]), labels_3d=torch.tensor([0, 1, 0]))))
    metric.process({}, samples)
    out = metric.evaluate(size=len(samples))
    res = json.load(open(tmp_path / 'eval2' / 'metrics.json'))
    assert res['num_gt']['0-50']['car'] == 4
    assert res['AP']['0-50']['car']['4.0'] == pytest.approx(1.0)
    assert res['AP']['0-50']['car']['0.5'] < 0.9
    assert out['AsyncDepth/pedestrian_AP_0-50'] == pytest.approx(1.0)


def test_metric_names_missing_inputs(tmp_path):
    metric = METRICS.build(dict(type='AsyncDepthDetMetric', ann_file=str(tmp_path / 'no.pkl')))
    metric.dataset_meta = dict(classes=('car', ))
    with pytest.raises(KeyError, match='lidar2cam'):
        metric.process({}, [dict(sample_idx=0, pred_instances_3d=dict(
            bboxes_3d=CameraInstance3DBoxes(torch.zeros(0, 7)), scores_3d=torch.zeros(0),
            labels_3d=torch.zeros(0, dtype=torch.long)))])
    with pytest.raises(FileNotFoundError, match='no.pkl'):
        metric.compute_metrics([])


def test_metric_maps_info_labels_to_the_evaluated_classes(tmp_path):
    """Info-file labels index the info's own classes; a config that evaluates a subset in
    another order (here only 'pedestrian') must not score cars as pedestrians."""
    front = cam2ego_of(0.0, t=(1.5, 0.0, 1.6))
    ann = str(tmp_path / 'infos.pkl')
    frames, _, _ = _write_infos(ann, front)
    metric = METRICS.build(dict(type='AsyncDepthDetMetric', ann_file=ann, plot_curves=False,
                                output_dir=str(tmp_path / 'eval')))
    metric.dataset_meta = dict(classes=('pedestrian', ))
    samples = []
    for f in frames:
        peds = [i['bbox_3d'] for i in f['instances'] if i['bbox_label_3d'] == 1]
        samples.append(dict(sample_idx=f['sample_idx'], pred_instances_3d=dict(
            bboxes_3d=LiDARInstance3DBoxes(torch.tensor(peds, dtype=torch.float32)),
            scores_3d=torch.full((len(peds), ), 0.9), labels_3d=torch.zeros(len(peds),
                                                                           dtype=torch.long))))
    metric.process({}, samples)
    out = metric.evaluate(size=len(samples))
    res = json.load(open(tmp_path / 'eval' / 'metrics.json'))
    n_peds = sum(i['bbox_label_3d'] == 1 for f in frames for i in f['instances'])
    assert res['num_gt']['0-50'] == {'pedestrian': n_peds}
    assert out['AsyncDepth/mAP'] == pytest.approx(1.0)


def _perfect(frames, sample_idx, tokens):
    out = []
    for f, idx, tok in zip(frames, sample_idx, tokens):
        gt = [i for i in f['instances'] if i['bbox_label_3d'] >= 0]
        out.append(dict(sample_idx=idx, **({} if tok is None else dict(token=tok)),
                        pred_instances_3d=dict(
                            bboxes_3d=LiDARInstance3DBoxes(torch.tensor(
                                [i['bbox_3d'] for i in gt], dtype=torch.float32)),
                            scores_3d=torch.full((len(gt), ), 0.9),
                            labels_3d=torch.tensor([i['bbox_label_3d'] for i in gt]))))
    return out


def test_metric_matches_frames_by_token_not_by_index(tmp_path, monkeypatch):
    """Predictions from a test dataset whose info file numbers the frames differently
    (another create_data run) are matched by token, and a token the evaluator's file
    lacks is an error naming that file; without tokens the index is used, with a warning."""
    ann = str(tmp_path / 'infos.pkl')
    frames, _, _ = _write_infos(ann, cam2ego_of(0.0, t=(1.5, 0.0, 1.6)))
    logged = []
    monkeypatch.setattr(metric_module, 'print_log', lambda msg, **kw: logged.append(msg))

    def run(samples, out):
        metric = METRICS.build(dict(type='AsyncDepthDetMetric', ann_file=ann,
                                    plot_curves=False, output_dir=str(tmp_path / out)))
        metric.dataset_meta = dict(classes=('car', 'pedestrian'))
        metric.process({}, samples)
        return metric.evaluate(size=len(samples))
    # the other file's frame 0 is this file's frame 1, and vice versa
    swapped = _perfect(frames, [1, 0], ['frame-0', 'frame-1'])
    assert run(swapped, 'a')['AsyncDepth/mAP'] == pytest.approx(1.0)
    # by index alone the same predictions would land on the wrong frames
    assert run(_perfect(frames, [1, 0], [None, None]), 'b')['AsyncDepth/mAP'] < 0.9
    assert sum('by sample_idx only' in m for m in logged) == 1
    with pytest.raises(ValueError, match=r'frame other-0 \(sample_idx 0\).*infos\.pkl.*'
                                         r'its sample 0 is frame frame-0'):
        run(_perfect(frames, [0, 1], ['other-0', 'frame-1']), 'c')


def test_an_unknown_visible_camera_is_refused_when_built(tmp_path):
    ann = str(tmp_path / 'infos.pkl')
    mmengine.dump(dict(metainfo=dict(classes=['car']), data_list=[
        dict(sample_idx=0, token='f0', images=dict(cam0={}, cam2={}), instances=[])]), ann)
    with pytest.raises(KeyError, match=r"'cam9' is not a camera of .*infos\.pkl.*cam0, cam2"):
        METRICS.build(dict(type='AsyncDepthDetMetric', ann_file=ann, visible_camera='cam9'))
    METRICS.build(dict(type='AsyncDepthDetMetric', ann_file=ann, visible_camera='cam2'))
