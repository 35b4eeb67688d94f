"""ClassNMSCenterHead on hand-built heatmaps: cars by circle NMS, pedestrians by rotated
NMS on footprints x 2.5, the other classes as the stock CenterHead; the paper configs pin
the rule per class."""
import math
import os.path as osp

import pytest
import torch
from conftest import REPO
from mmdet3d.registry import MODELS
from mmdet3d.structures import LiDARInstance3DBoxes
from mmdet3d.utils import register_all_modules
from mmengine.config import Config

import asyncdepth_plugin  # noqa: F401
from asyncdepth_plugin.models import task_nms_rules

register_all_modules(init_default_scope=True)
CPU_LSS = osp.join(REPO, 'configs', 'lss',
                   'lss_r18-scratch_resnet-bev_centerhead_1xb2-3000it_synthtown-lyft.py')
PAPER_LSS = {name: osp.join(REPO, 'configs', folder, prefix + rest) for name, rest in (
    ('lyft', '_swin-t_resnet-bev_centerhead_4xb2-20e_lyft-resplit.py'),
    ('ithaca365', '_swin-t_resnet-bev_centerhead_4xb2-20e_ithaca365.py'))
    for folder, prefix in (('lss', 'lss'), ('asyncdepth', 'lss-asyncdepth'))}


@pytest.fixture(scope='module')
def head():
    return MODELS.build(Config.fromfile(CPU_LSS).model).bbox_head.eval()


def _preds(head, peaks):
    """peaks: task -> [(iy, ix, logit, size)]; every other cell far below the threshold."""
    step = head.test_cfg['voxel_size'][0] * head.test_cfg['out_size_factor']
    n = int(round((head.test_cfg['pc_range'][0] * -2) / step))
    out = []
    for task in range(len(head.class_names)):
        heat = torch.full((1, 1, n, n), -10.0)
        dim = torch.zeros(1, 3, n, n)
        for iy, ix, logit, size in peaks.get(task, []):
            heat[0, 0, iy, ix] = logit
            dim[0, :, iy, ix] = math.log(size)
        rot = torch.zeros(1, 2, n, n)
        rot[:, 1] = 1.0
        out.append([dict(reg=torch.full((1, 2, n, n), 0.5), height=torch.zeros(1, 1, n, n),
                         dim=dim, rot=rot, vel=torch.zeros(1, 2, n, n), heatmap=heat)])
    return tuple(out)


def _count(result, label):
    return int((result.labels_3d == label).sum())


def test_cars_circle_pedestrians_scaled_others_as_stock(head):
    from mmdet3d.models.dense_heads import CenterHead
    names = [n[0] for n in head.class_names]
    car, truck, ped = names.index('car'), names.index('truck'), names.index('pedestrian')
    peaks = {
        # two small cars 1.6 m apart: no overlap (rotated NMS keeps both), centres within
        # 2 m (circle NMS keeps the better one)
        car: [(64, 64, 3.0, 0.5), (64, 66, 2.0, 0.5)],
        # two pedestrians 0.8 m apart, 0.6 m wide: apart at their size, IoU 0.30 x 2.5
        ped: [(40, 64, 3.0, 0.6), (40, 65, 2.0, 0.6)],
        # trucks: a disjoint pair and an overlapping pair, as the stock head
        truck: [(90, 64, 3.0, 0.6), (90, 65, 2.0, 0.6), (100, 64, 3.0, 4.0),
                (100, 65, 2.0, 4.0)],
    }
    preds = _preds(head, peaks)
    metas = [dict(box_type_3d=LiDARInstance3DBoxes)]
    ours = head.predict_by_feat(preds, metas)[0]
    stock = CenterHead.predict_by_feat(head, preds, metas)[0]     # one 'rotate' for all
    assert (_count(stock, car), _count(stock, ped), _count(stock, truck)) == (2, 2, 3)
    assert (_count(ours, car), _count(ours, ped), _count(ours, truck)) == (1, 1, 3)
    assert len(ours.labels_3d) == 5
    # what is kept is the better box, in the stock box convention (bottom centre)
    best_car = ours.bboxes_3d.tensor[ours.labels_3d == car][0]
    assert best_car[0].item() == pytest.approx((64 + 0.5) * 0.8 - 51.2, abs=1e-4)
    assert best_car[2].item() == pytest.approx(-0.25)
    t_ours = ours.bboxes_3d.tensor[ours.labels_3d == truck]
    t_stock = stock.bboxes_3d.tensor[stock.labels_3d == truck]
    assert torch.allclose(t_ours.sort(0)[0], t_stock.sort(0)[0])


def test_rules_follow_class_names_and_refuse_a_mixed_task():
    cfg = dict(nms_type='rotate', min_radius=[4, 0.85],
               class_nms=dict(car=dict(type='circle', min_radius=4.0),
                              pedestrian=dict(type='rotate', scale=2.5)))
    # the classes shorthand regroups tasks: each class keeps its rule
    assert task_nms_rules([['pedestrian'], ['car']], cfg) == [
        dict(type='rotate', scales=[2.5]), dict(type='circle', min_radius=4.0)]
    assert task_nms_rules([['truck', 'pedestrian']], cfg) == [
        dict(type='rotate', scales=[1.0, 2.5])]
    with pytest.raises(ValueError, match="'car', 'truck'"):
        task_nms_rules([['car', 'truck']], cfg)
    with pytest.raises(ValueError, match='unknown keys'):
        task_nms_rules([['car']], dict(class_nms=dict(car=dict(type='rotate', radius=1))))


@pytest.mark.parametrize('name', sorted(PAPER_LSS), ids=lambda n: n)
def test_paper_configs_pin_the_authors_nms_rule_per_class(name):
    cfg = Config.fromfile(PAPER_LSS[name])
    m = cfg.model
    assert m.bbox_head.type == 'ClassNMSCenterHead'
    assert m.test_cfg.nms_type == 'rotate' and m.test_cfg.nms_thr == 0.2
    assert m.test_cfg.class_nms == dict(car=dict(type='circle', min_radius=4.0),
                                        pedestrian=dict(type='rotate', scale=2.5))
    tasks = [t.class_names for t in m.bbox_head.tasks]
    rules = task_nms_rules(tasks, m.test_cfg)
    by_class = {t[0]: r for t, r in zip(tasks, rules)}
    assert by_class['car'] == dict(type='circle', min_radius=4.0)
    assert by_class['pedestrian'] == dict(type='rotate', scales=[2.5])
    assert all(r == dict(type='rotate', scales=[1.0]) for c, r in by_class.items()
               if c not in ('car', 'pedestrian'))
