"""CenterHead with an NMS rule per class (the authors' Lift-Splat test settings).

mmdet3d 1.4's ``CenterHead`` applies one ``nms_type`` to every task. The authors' head
(their BEVFusion fork) takes one per task and scales the footprints of some classes before
the rotated overlap: circle NMS for cars, rotated NMS for the other classes with
pedestrians' boxes scaled by 2.5 (``centerhead_5c/default.yaml``, Ithaca365 likewise).

:class:`ClassNMSCenterHead` is the stock head with ``test_cfg['class_nms']``, keyed by
class NAME (so the ``classes`` shorthand, which drops and regroups tasks, keeps each
class's rule)::

    class_nms=dict(car=dict(type='circle', min_radius=4.0),
                   pedestrian=dict(type='rotate', scale=2.5))

A class not named gets ``test_cfg['nms_type']`` (stock: 'rotate', scale 1; 'circle' with
the task's ``min_radius``). The classes of one task are suppressed together, so they must
share the rule type (and, for circle, the radius). Training is the stock head's.
"""
from typing import Dict, List, Sequence, Tuple

import torch
from mmdet3d.models.dense_heads import CenterHead
from mmdet3d.registry import MODELS
from mmengine.structures import InstanceData

from ..ops import circle_nms, scaled_rotate_nms

__all__ = ['ClassNMSCenterHead', 'task_nms_rules']


def task_nms_rules(class_names: Sequence[Sequence[str]], test_cfg: dict) -> List[dict]:
    """Per task: ``dict(type='circle', min_radius=r)`` or ``dict(type='rotate',
    scales=[per class])`` from ``test_cfg['class_nms']`` and the task-wide defaults.

    A ``class_nms`` class that is in no task is ignored (a ``classes`` subset).

    Raises:
        ValueError: naming the classes of a task whose rules disagree, or the class with
            an unknown rule type or key.
    """
    table: Dict[str, dict] = dict(test_cfg.get('class_nms') or {})
    default = test_cfg.get('nms_type', 'rotate')
    radii = test_cfg.get('min_radius')
    rules = []
    for task_id, names in enumerate(class_names):
        per_class = []
        for name in names:
            rule = dict(table.get(name, dict(type=default)))
            kind = rule.pop('type', default)
            if kind not in ('circle', 'rotate'):
                raise ValueError(f"ClassNMSCenterHead: class_nms[{name!r}].type must be "
                                 f"'circle' or 'rotate', got {kind!r}")
            if kind == 'circle':
                if 'min_radius' not in rule and radii is None:
                    raise ValueError(f'ClassNMSCenterHead: circle NMS for {name!r} needs '
                                     'class_nms[...].min_radius or test_cfg.min_radius')
                value = float(rule.pop('min_radius', radii[task_id] if radii else 0.0))
            else:
                value = float(rule.pop('scale', 1.0))
            if rule:
                raise ValueError(f'ClassNMSCenterHead: unknown keys {sorted(rule)} in '
                                 f'class_nms[{name!r}] (circle: min_radius; rotate: scale)')
            per_class.append((kind, value))
        kinds = {k for k, _ in per_class}
        if len(kinds) > 1 or (kinds == {'circle'} and len({v for _, v in per_class}) > 1):
            raise ValueError(f'ClassNMSCenterHead: the classes {list(names)} of task {task_id} '
                             f'are suppressed together but have the rules {per_class}')
        kind = per_class[0][0]
        rules.append(dict(type='circle', min_radius=per_class[0][1]) if kind == 'circle' else
                     dict(type='rotate', scales=[v for _, v in per_class]))
    return rules


@MODELS.register_module()
class ClassNMSCenterHead(CenterHead):
    """mmdet3d's ``CenterHead`` whose test-time NMS follows a rule per class (module
    docstring); ``test_cfg`` as the stock head's plus ``class_nms``."""

    def _decode(self, preds_dict: dict, task_id: int) -> List[dict]:
        heatmap = preds_dict['heatmap'].sigmoid()
        dim = torch.exp(preds_dict['dim']) if self.norm_bbox else preds_dict['dim']
        rot = preds_dict['rot']
        return self.bbox_coder.decode(heatmap, rot[:, 0:1], rot[:, 1:2], preds_dict['height'],
                                      dim, preds_dict.get('vel'), reg=preds_dict['reg'],
                                      task_id=task_id)

    def _rotate(self, det: dict, meta: dict, scales: Sequence[float]) -> dict:
        cfg = self.test_cfg
        boxes, scores = det['bboxes'], det['scores'].reshape(-1)
        labels = (det['labels'].long() if len(scales) > 1 else
                  torch.zeros_like(scores, dtype=torch.long))
        keep = scores >= cfg['score_threshold'] if cfg['score_threshold'] > 0 else (
            torch.ones_like(scores, dtype=torch.bool))
        boxes, scores, labels = boxes[keep], scores[keep], labels[keep]
        if scores.numel():
            bev = meta['box_type_3d'](boxes, self.bbox_coder.code_size).bev
            sel = scaled_rotate_nms(bev, scores, labels, scales, cfg['nms_thr'],
                                    cfg['pre_max_size'], cfg['post_max_size'])
            boxes, scores, labels = boxes[sel], scores[sel], labels[sel]
        post = cfg.get('post_center_limit_range')
        if post is not None and len(post) > 0 and boxes.shape[0]:
            post = boxes.new_tensor(post)
            inside = ((boxes[:, :3] >= post[:3]) & (boxes[:, :3] <= post[3:])).all(1)
            boxes, scores, labels = boxes[inside], scores[inside], labels[inside]
        return dict(bboxes=boxes, scores=scores, labels=labels)

    def _circle(self, det: dict, min_radius: float) -> dict:
        boxes, scores = det['bboxes'], det['scores'].reshape(-1)
        keep = circle_nms(boxes[:, :2], scores, min_radius,
                          post_max_size=self.test_cfg['post_max_size'])
        return dict(bboxes=boxes[keep], scores=scores[keep], labels=det['labels'][keep])

    def predict_by_feat(self, preds_dicts: Tuple[List[dict]], batch_input_metas: List[dict],
                        *args, **kwargs) -> List[InstanceData]:
        rules = task_nms_rules(self.class_names, self.test_cfg)
        per_task = []
        for task_id, preds in enumerate(preds_dicts):
            rule = rules[task_id]
            dets = self._decode(preds[0], task_id)
            per_task.append([self._circle(d, rule['min_radius']) if rule['type'] == 'circle'
                             else self._rotate(d, batch_input_metas[i], rule['scales'])
                             for i, d in enumerate(dets)])
        out = []
        offsets = [sum(self.num_classes[:t]) for t in range(len(self.num_classes))]
        for i, meta in enumerate(batch_input_metas):
            boxes = torch.cat([task[i]['bboxes'] for task in per_task])
            boxes[:, 2] = boxes[:, 2] - boxes[:, 5] * 0.5            # centre -> bottom
            res = InstanceData()
            res.bboxes_3d = meta['box_type_3d'](boxes, self.bbox_coder.code_size)
            res.scores_3d = torch.cat([task[i]['scores'] for task in per_task])
            res.labels_3d = torch.cat([task[i]['labels'].int() + off
                                       for task, off in zip(per_task, offsets)])
            out.append(res)
        return out
