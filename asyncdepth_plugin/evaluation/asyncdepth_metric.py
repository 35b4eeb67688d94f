"""``AsyncDepthDetMetric``: the paper's evaluation, for ``val_evaluator`` / ``test_evaluator``.

Reads the ground truth from the info file, collects predictions from the model outputs
(per camera for monocular detectors, per frame for multi-view ones), moves everything into
each frame's ego frame, and hands arrays to :func:`evaluate_detections`.

Predictions are matched to their ground-truth frame by the frame ``token`` (packed by
``PackAsyncDepthInputs``): a prediction whose token is not in ``ann_file`` is an error,
so an evaluator reading another info file than the test dataset cannot score against
the wrong frames. Predictions without a token (a pipeline packing with the stock meta
keys) fall back to ``sample_idx`` matching, with a logged warning.

Info-file fields it reads, per frame of ``data_list``: ``sample_idx``, ``token``; ``lidar_points.
lidar2ego`` (4, 4); ``instances[*]`` with ``bbox_3d`` (LiDAR frame, bottom centre, 7),
``bbox_label_3d`` (-1 for classes not evaluated) and ``num_lidar_pts``; for the camera
field-of-view filter ``images[cam]`` with ``cam2img``, ``lidar2cam``, ``height``,
``width``; for the localisation filter ``accurate_localization`` (bool, default True).
"""
import logging
import os.path as osp
from collections import defaultdict
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import torch
from mmdet3d.registry import METRICS
from mmdet3d.structures import CameraInstance3DBoxes, LiDARInstance3DBoxes
from mmengine.evaluator import BaseMetric
from mmengine.fileio import load
from mmengine.logging import MMLogger, print_log

from ..structures import transform_lidar_boxes
from .camera_fov import boxes_visible_in_camera
from .camera_merge import merge_camera_predictions
from .detection_eval import DEFAULT_RANGES, evaluate_detections
from .frame_boxes import FrameBoxes
from .frame_dump import save_frame_dump
from .report import format_tables, save_report

__all__ = ['AsyncDepthDetMetric', 'evaluate_by_history', 'history_bucket_labels']


@METRICS.register_module()
class AsyncDepthDetMetric(BaseMetric):
    """Centre-distance AP by range, ATE/ASE/AOE and DS, as in the AsyncDepth paper.

    Args:
        ann_file (str, optional): Info file (mmdet3d v2 format) of the evaluated split.
            The configs write the test dataset's own (``data_root`` + ``ann_file``); the
            shorthands ``data_root`` and ``test_ann_file`` set both.
        dist_ths (Sequence[float]): Matching thresholds. Defaults to (0.5, 1, 2, 4).
        dist_th_tp (float): Threshold of the TP errors. Defaults to 2.0.
        ranges (Sequence[tuple]): (name, lo, hi) buckets. Defaults to 0-30, 30-50, 0-50.
        main_range (str): Headline bucket. Defaults to '0-50'.
        empty_class (str): 'zero' (the authors') or 'nan'; see evaluate_detections.
        camera_merge (dict): ``nms_thr``, ``score_thr``, ``max_num`` of the per-frame merge
            of monocular predictions. Defaults to the authors' (0.05, 0.01, 500).
        visible_camera (str, optional): Keep only ground truth and predictions visible in
            this camera (Ithaca365: 'cam0'). Defaults to None.
        min_gt_lidar_pts (int): Ground truth with fewer LiDAR points (``num_lidar_pts``
            of the info file) is not evaluated. Defaults to 1: boxes without points are
            left out, as the nuScenes devkit (and the authors' evaluation, built on it)
            does. Unknown counts (-1) are evaluated, with a logged warning.
        gt_point_counts (str): Which counts that threshold applies to. 'annotation' (the
            authors' protocol, and their tables): only counts of the annotation tables
            (``num_lidar_pts_source`` 'annotation'; Ithaca365). The real Lyft tables hold
            -1, so the authors' filter never fires there and every annotated box in
            range is evaluated, whether a LiDAR point hits it or not. 'counted': also the
            counts tools/create_data.py computed in the keyframe sweep where the tables
            have none (Lyft), which drops the boxes no point hits. Defaults to
            'annotation'.
        history_buckets (Sequence[int], optional): Also evaluate the frames grouped by
            the number of past traversals their info lists (under ``history='past'``:
            the earlier drives), e.g. ``(0, 1, 2, 3)`` for 0, 1, 2 and 3 or more; the
            last bucket is open. In ``metrics.json`` as ``by_history`` and logged as
            ``mAP_hist<bucket>``. Defaults to None.
        save_frames (bool): Also write ``frames.npz`` to ``output_dir``: the evaluated
            frames' ground truth and predictions with their test scene and traversal
            count (:mod:`.frame_dump`), for paired comparisons of two runs
            (:func:`~.bootstrap.paired_bootstrap_gain`). Defaults to False.
        only_accurate_localization (bool): Skip frames whose info says
            ``accurate_localization: False`` (Ithaca365). Defaults to False.
        output_dir (str, optional): Where metrics.json / metrics.md / PR curves go.
            Defaults to ``<log dir>/asyncdepth_eval``.
        plot_curves (bool): Write the precision-recall PNGs. Defaults to True.
        method_name (str): Row label of the tables. Defaults to 'this run'.
        collect_device (str): 'cpu' or 'gpu', for distributed collection.
        prefix (str): Prefix of the logged metric names. Defaults to 'AsyncDepth'.
    """
    default_prefix = 'AsyncDepth'

    def __init__(self, ann_file: Optional[str] = None,
                 dist_ths: Sequence[float] = (0.5, 1.0, 2.0, 4.0), dist_th_tp: float = 2.0,
                 ranges: Sequence[Tuple[str, float, float]] = DEFAULT_RANGES,
                 main_range: str = '0-50', empty_class: str = 'zero',
                 camera_merge: dict = dict(nms_thr=0.05, score_thr=0.01, max_num=500),
                 visible_camera: Optional[str] = None,
                 only_accurate_localization: bool = False, output_dir: Optional[str] = None,
                 plot_curves: bool = True, method_name: str = 'this run',
                 collect_device: str = 'cpu', prefix: Optional[str] = None,
                 min_gt_lidar_pts: int = 1, gt_point_counts: str = 'annotation',
                 history_buckets: Optional[Sequence[int]] = None,
                 save_frames: bool = False) -> None:
        super().__init__(collect_device=collect_device, prefix=prefix)
        if gt_point_counts not in ('annotation', 'counted'):
            raise ValueError("gt_point_counts must be 'annotation' (the authors' protocol) "
                             f"or 'counted', got {gt_point_counts!r}")
        self.gt_point_counts = gt_point_counts
        self.history_buckets = _check_buckets(history_buckets)
        self.save_frames = bool(save_frames)
        self.ann_file = ann_file
        self.eval_kwargs = dict(dist_ths=tuple(dist_ths), dist_th_tp=dist_th_tp,
                                ranges=tuple(tuple(r) for r in ranges),
                                main_range=main_range, empty_class=empty_class,
                                min_gt_points=int(min_gt_lidar_pts))
        self.camera_merge = dict(camera_merge)
        self.visible_camera = visible_camera
        self.only_accurate_localization = only_accurate_localization
        self.output_dir = output_dir
        self.plot_curves = plot_curves
        self.method_name = method_name
        self._warned_no_token = self._warned_unknown_pts = False
        if visible_camera is not None and ann_file is not None and osp.isfile(ann_file):
            # checked now, not after the whole test loop
            frames = load(ann_file)['data_list']
            cams = sorted(frames[0].get('images', {})) if frames else []
            if frames and visible_camera not in cams:
                raise KeyError(f'visible_camera {visible_camera!r} is not a camera of '
                               f'{ann_file} (its cameras: {", ".join(cams) or "none"})')

    # ------------------------------------------------------------------ collection
    def process(self, data_batch: Any, data_samples: Sequence[dict]) -> None:
        """Keep each sample's predictions (moved to CPU) with what is needed to place them.

        Args:
            data_batch (dict): Unused.
            data_samples (Sequence[dict]): Model outputs with ``pred_instances_3d``
                (``bboxes_3d``, ``scores_3d``, ``labels_3d``), ``sample_idx`` and, for
                camera-frame boxes, ``lidar2cam``.
        """
        for ds in data_samples:
            pred = ds['pred_instances_3d']
            boxes = pred['bboxes_3d']
            if isinstance(boxes, CameraInstance3DBoxes):
                kind = 'camera'
                if 'lidar2cam' not in ds:
                    raise KeyError(f'sample {ds.get("sample_idx")}: camera-frame predictions '
                                   'need the lidar2cam meta key (Pack3DDetInputs meta_keys)')
            elif isinstance(boxes, LiDARInstance3DBoxes):
                kind = 'lidar'
            else:
                raise TypeError(f'sample {ds.get("sample_idx")}: unsupported box type '
                                f'{type(boxes).__name__}')
            self.results.append(dict(
                sample_idx=ds['sample_idx'], token=ds.get('token'), kind=kind,
                boxes=boxes.tensor.detach().cpu()[:, :7].numpy(),
                scores=pred['scores_3d'].detach().cpu().numpy(),
                labels=pred['labels_3d'].detach().cpu().numpy(),
                lidar2cam=np.asarray(ds.get('lidar2cam', np.eye(4)), dtype=np.float64)))

    # ------------------------------------------------------------------ evaluation
    def _frame_filters(self, info, lidar2ego):
        """Per-frame box filter (ego-frame LiDARInstance3DBoxes -> bool mask) or None."""
        if self.visible_camera is None:
            return None
        cam = info.get('images', {}).get(self.visible_camera)
        if cam is None:
            raise KeyError(f'frame {info["sample_idx"]}: no camera {self.visible_camera!r} '
                           f'in the info file {self.ann_file}')
        ego2cam = np.asarray(cam['lidar2cam']) @ np.linalg.inv(lidar2ego)

        def visible(boxes_ego):
            if len(boxes_ego) == 0:
                return np.zeros(0, dtype=bool)
            return boxes_visible_in_camera(boxes_ego.corners.numpy(), ego2cam, cam['cam2img'],
                                           (cam['height'], cam['width']))
        return visible

    def _gt_frame(self, info, lidar2ego, keep, label_map):
        inst = [dict(i, bbox_label_3d=label_map.get(i['bbox_label_3d'], -1))
                for i in info.get('instances', [])]
        inst = [i for i in inst if i['bbox_label_3d'] >= 0]
        boxes = np.array([i['bbox_3d'] for i in inst], dtype=np.float64).reshape(-1, 7)
        boxes = transform_lidar_boxes(boxes, lidar2ego)
        ego = LiDARInstance3DBoxes(torch.as_tensor(boxes, dtype=torch.float32))
        fb = FrameBoxes(token=str(info['sample_idx']), centers=ego.gravity_center.numpy(),
                        sizes=boxes[:, 3:6], yaws=boxes[:, 6],
                        labels=[i['bbox_label_3d'] for i in inst],
                        num_pts=[self._point_count(i) for i in inst])
        if (fb.num_pts < 0).any() and not self._warned_unknown_pts:
            if self.gt_point_counts == 'annotation':
                print_log(f'AsyncDepthDetMetric: {self.ann_file} has boxes whose annotation '
                          'table gives no LiDAR point count (the real Lyft tables: -1); they '
                          "are evaluated whatever their points, as the authors' evaluation "
                          "does (gt_point_counts='counted' applies the counts of the "
                          'keyframe sweep instead)', logger='current')
            else:
                print_log(f'AsyncDepthDetMetric: {self.ann_file} has boxes without a LiDAR '
                          'point count (num_lidar_pts -1 or absent); they are evaluated '
                          'whatever their points (re-run tools/create_data.py, which '
                          'computes the counts)', logger='current', level=logging.WARNING)
            self._warned_unknown_pts = True
        return fb.select(keep(ego)) if keep is not None else fb

    def _point_count(self, inst: dict) -> int:
        """The LiDAR point count the ground-truth filter sees (-1: unknown, evaluated)."""
        n = int(inst.get('num_lidar_pts', -1))
        if self.gt_point_counts == 'annotation' and \
                inst.get('num_lidar_pts_source', 'annotation') != 'annotation':
            return -1
        return n

    def _pred_frame(self, token, parts, lidar2ego, num_classes, keep):
        cams = [p for p in parts if p['kind'] == 'camera']
        lidars = [p for p in parts if p['kind'] == 'lidar']
        if cams and lidars:
            raise ValueError(f'frame {token}: both camera- and LiDAR-frame predictions')
        if cams:
            merged = merge_camera_predictions(
                [dict(bboxes_3d=CameraInstance3DBoxes(torch.as_tensor(p['boxes'])),
                      scores_3d=torch.as_tensor(p['scores']),
                      labels_3d=torch.as_tensor(p['labels']),
                      cam2ego=lidar2ego @ np.linalg.inv(p['lidar2cam'])) for p in cams],
                num_classes=num_classes, **self.camera_merge)
            ego = merged['bboxes_3d']
            scores, labels = merged['scores_3d'].numpy(), merged['labels_3d'].numpy()
            boxes = ego.tensor.numpy().astype(np.float64)
        else:
            if len(lidars) > 1:
                raise ValueError(f'frame {token}: {len(lidars)} LiDAR-frame prediction sets')
            boxes = transform_lidar_boxes(lidars[0]['boxes'], lidar2ego)
            scores, labels = lidars[0]['scores'], lidars[0]['labels']
            ego = LiDARInstance3DBoxes(torch.as_tensor(boxes, dtype=torch.float32))
        fb = FrameBoxes(token=token, centers=ego.gravity_center.numpy(), sizes=boxes[:, 3:6],
                        yaws=boxes[:, 6], labels=labels, scores=scores)
        return fb.select(keep(ego)) if keep is not None else fb

    def build_frames(self, results: List[dict], with_meta: bool = False
                     ) -> Union[Tuple[List[FrameBoxes], List[FrameBoxes]],
                                Tuple[List[FrameBoxes], List[FrameBoxes], List[dict]]]:
        """Ground truth and predictions of the evaluated frames, in their ego frames.

        Args:
            results (list[dict]): What :meth:`process` collected.
            with_meta (bool): Also return, per ground-truth frame, ``scene`` (its drive;
                '' when the info has none) and ``num_past`` (the past traversals its
                info lists).

        Returns:
            tuple: (ground truth, predictions) or (ground truth, predictions, meta).
        """
        if self.ann_file is None:
            raise ValueError('AsyncDepthDetMetric: no ann_file. Set it to the test '
                             "dataset's info file (data_root + ann_file)")
        if not osp.isfile(self.ann_file):
            raise FileNotFoundError(f'info file {self.ann_file!r} not found')
        data = load(self.ann_file)
        infos = {info['sample_idx']: info for info in data['data_list']}
        classes = self.dataset_meta['classes']
        label_map = _label_map(data.get('metainfo', {}).get('classes'), classes)
        by_token = {info.get('token'): k for k, info in infos.items()}
        by_frame = defaultdict(list)
        for r in results:
            by_frame[self._match(r, infos, by_token)].append(r)
        gts, preds, meta, skipped = [], [], [], 0
        for idx, parts in by_frame.items():
            info = infos[idx]
            if self.only_accurate_localization and not info.get('accurate_localization', True):
                skipped += 1
                continue
            lidar2ego = np.asarray(info['lidar_points']['lidar2ego'], dtype=np.float64)
            keep = self._frame_filters(info, lidar2ego)
            gts.append(self._gt_frame(info, lidar2ego, keep, label_map))
            preds.append(self._pred_frame(str(idx), parts, lidar2ego, len(classes), keep))
            meta.append(dict(scene=str(info.get('scene', '')),
                             num_past=len(info.get('past_traversals', []))))
        if len(by_frame) < len(infos):
            print_log(f'AsyncDepthDetMetric: {len(by_frame)} of {len(infos)} frames of '
                      f'{self.ann_file} have predictions; evaluating those only',
                      logger='current')
        if skipped:
            print_log(f'AsyncDepthDetMetric: {skipped} frames without accurate localisation '
                      'skipped', logger='current')
        return (gts, preds, meta) if with_meta else (gts, preds)

    def _match(self, result, infos, by_token):
        """The ``sample_idx`` of the info frame a prediction belongs to (by token)."""
        idx, token = result['sample_idx'], result.get('token')
        if token is None:
            if not self._warned_no_token:
                print_log('AsyncDepthDetMetric: predictions carry no frame token (pack with '
                          "PackAsyncDepthInputs, or add 'token' to meta_keys); matching "
                          f'them to {self.ann_file} by sample_idx only', logger='current',
                          level=logging.WARNING)
                self._warned_no_token = True
            if idx not in infos:
                raise KeyError(f'prediction for sample {idx}, which is not in {self.ann_file}')
            return idx
        match = by_token.get(token)
        if match is None:
            at = infos.get(idx, {}).get('token')
            raise ValueError(
                f'prediction for frame {token} (sample_idx {idx}): no such frame in the '
                f"evaluator's ground truth {self.ann_file}"
                + (f' (its sample {idx} is frame {at})' if at else '') + '. The evaluator '
                "reads another info file than the test dataset's: set the evaluator's "
                "ann_file to the dataset's (the shorthands data_root / test_ann_file set "
                'both)')
        return match

    def compute_metrics(self, results: List[dict]) -> Dict[str, float]:
        """Evaluate, write the report files, and return the logged scalars.

        Returns:
            dict[str, float]: ``mAP``, ``ATE``, ``ASE``, ``AOE``, ``DS`` of the main range,
            ``mAP_<range>`` per range, and ``<class>_AP_<range>`` per class and range.
        """
        classes = list(self.dataset_meta['classes'])
        gts, preds, meta = self.build_frames(results, with_meta=True)
        res = evaluate_detections(gts, preds, classes, **self.eval_kwargs)
        out_dir = self.output_dir or self._default_output_dir()
        if self.history_buckets is not None:
            res['by_history'] = evaluate_by_history(
                gts, preds, [m['num_past'] for m in meta], classes, self.history_buckets,
                **self.eval_kwargs)
        if self.save_frames:
            save_frame_dump(osp.join(out_dir, 'frames.npz'), gts, preds, classes,
                            [m['scene'] for m in meta], [m['num_past'] for m in meta])
        files = save_report(res, classes, out_dir, method=self.method_name,
                            plot=self.plot_curves)
        print_log('\n' + format_tables(res, classes, self.method_name), logger='current')
        if 'by_history' in res:
            print_log('AsyncDepthDetMetric: mAP by past traversals: ' + ', '.join(
                f"{b}: {_pct(v['mAP'])} ({v['num_frames']} frames)"
                for b, v in res['by_history'].items()), logger='current')
        print_log(f'AsyncDepthDetMetric: report written to {files["markdown"]} and '
                  f'{files["json"]}', logger='current')
        out = {k: v for k, v in res['main'].items() if k != 'range'}
        for r, v in res['mAP'].items():
            out[f'mAP_{r}'] = v
        for r, per_class in res['mAP_class'].items():
            for c, v in per_class.items():
                out[f'{c}_AP_{r}'] = v
        for b, v in res.get('by_history', {}).items():
            out[f'mAP_hist{b}'] = v['mAP']
        return out

    @staticmethod
    def _default_output_dir():
        logger = MMLogger.get_current_instance()
        log_file = getattr(logger, 'log_file', None)
        base = osp.dirname(log_file) if log_file else '.'
        return osp.join(base, 'asyncdepth_eval')


def _pct(v):
    return 'nan' if v is None or not np.isfinite(v) else f'{100 * v:.1f}'


def _check_buckets(buckets):
    if buckets is None:
        return None
    try:
        out = tuple(int(b) for b in buckets)
    except (TypeError, ValueError):
        raise ValueError(f'history_buckets must be integers, got {buckets!r}') from None
    if not out or out[0] != 0 or any(b >= a for a, b in zip(out[1:], out)) or \
            any(int(b) != b for b in buckets):
        raise ValueError('history_buckets must be increasing integers starting at 0, e.g. '
                         f'(0, 1, 2, 3), got {buckets!r}')
    return out


def history_bucket_labels(buckets: Sequence[int]) -> List[str]:
    """'0', '1', ..., and 'k+' for the last, open bucket."""
    return [str(b) for b in buckets[:-1]] + [f'{buckets[-1]}+']


def evaluate_by_history(gts: Sequence[FrameBoxes], preds: Sequence[FrameBoxes],
                        num_past: Sequence[int], classes: Sequence[str],
                        buckets: Sequence[int], **eval_kwargs) -> Dict[str, dict]:
    """The metric on the frames of each history bucket.

    Args:
        gts, preds: The evaluated frames (as :func:`evaluate_detections` takes them).
        num_past (Sequence[int]): (F,) past traversals of each ground-truth frame.
        classes (Sequence[str]): Class names.
        buckets (Sequence[int]): Increasing lower bounds from 0; the last is open.
        **eval_kwargs: The metric's arguments of :func:`evaluate_detections`.

    Returns:
        dict: bucket label -> ``num_frames``, ``mAP``, ``DS`` (main range), ``AP``
        {class: AP} and ``num_gt`` {class: int} of the main range; ``mAP`` and ``DS``
        are None for a bucket without frames.
    """
    num_past = np.asarray(num_past, dtype=np.int64)
    which = np.searchsorted(np.asarray(buckets), num_past, side='right') - 1
    by_token = {p.token: p for p in preds}
    main = eval_kwargs.get('main_range', '0-50')
    out = {}
    for k, label in enumerate(history_bucket_labels(buckets)):
        sel = [g for g, w in zip(gts, which) if w == k]
        if not sel:
            out[label] = dict(num_frames=0, mAP=None, DS=None, AP={}, num_gt={})
            continue
        sub_preds = [by_token[g.token] for g in sel if g.token in by_token]
        res = evaluate_detections(sel, sub_preds, classes, with_curves=False, **eval_kwargs)
        out[label] = dict(num_frames=len(sel), mAP=res['mAP'][main], DS=res['DS'][main],
                          AP=dict(res['mAP_class'][main]), num_gt=dict(res['num_gt'][main]))
    return out


def _label_map(info_classes, classes):
    """Info-file label -> evaluated class index (-1: not evaluated). The info file's labels
    index its own ``metainfo.classes``; a config may evaluate a subset or another order."""
    classes = list(classes)
    if not info_classes:
        return {i: i for i in range(len(classes))}
    return {i: (classes.index(c) if c in classes else -1) for i, c in enumerate(info_classes)}
