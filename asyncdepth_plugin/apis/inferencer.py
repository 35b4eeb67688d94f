"""AsyncDepthInferencer: a trained detector on a car's cameras, with past LiDAR from a map.

mmdet3d's inferencer conventions (mmengine ``BaseInferencer``: ``preprocess`` ->
``forward`` (``model.test_step``) -> ``visualize`` -> ``postprocess``, keyword arguments
dispatched by the ``*_kwargs`` sets). The pipeline is the config's test pipeline with
``LoadPastTraversals`` (the offline index's choice, read from the traversal store)
replaced by ``MapPastTraversals`` (the map's answer for the pose and the time), so a frame
whose map answer equals the index's gives exactly what ``tools/test.py`` gives.

One input is one frame::

    dict(images={'CAM_FRONT': dict(img_path=..., cam2img=(3x3 or 4x4), lidar2cam=(4x4)),
                 ...},
         ego2global=(4x4), lidar2ego=(4x4), timestamp=seconds,
         scene='drive name, optional: never its own history', token='optional')

Monocular configs (FCOS3D, ``load_type='mv_image_based'``) run each camera as a sample,
multi-view configs (Lift-Splat) the whole frame. Baseline configs need no map.

Output per frame (``postprocess``): ``bboxes_3d_lidar`` (K, 7) (x, y, z bottom centre,
dx, dy, dz, yaw; LiDAR frame), ``bboxes_3d_cam`` (K, 7) in the frame of camera
``cams[k]`` (monocular: the camera that saw the box; multi-view: the camera whose optical
axis is closest to the box centre's direction), ``scores_3d`` (K,), ``labels_3d`` (K,),
``cams`` (K,), ``traversals`` (the map's choice), ``latency_ms`` (``query``, ``render``,
``model``, ``pipeline`` (the other transforms)).
"""
import copy
import time
from collections import defaultdict
from typing import Dict, List, Optional, Sequence, Union

import numpy as np
import torch
from mmdet3d.structures import Box3DMode, CameraInstance3DBoxes, LiDARInstance3DBoxes
from mmengine.config import Config
from mmengine.dataset import Compose, pseudo_collate
from mmengine.infer import BaseInferencer
from mmengine.registry import init_default_scope

from ..datasets.frame_samples import frame_samples, is_mono_pipeline
from ..datasets.traversals.map import TraversalMap
from ..engine.model_loading import default_device, load_model

__all__ = ['AsyncDepthInferencer', 'frame_input']

_STAGES = {'MapPastTraversals': 'query', 'AsyncDepthRenderer': 'render'}


def frame_input(info: dict, data_root: str = '') -> dict:
    """An inferencer input from an info-file frame (tools/create_data.py): the cameras'
    records (image paths under ``data_root``, calibration), pose, time and drive name."""
    import os.path as osp
    return dict(images={cam: dict(img, img_path=osp.join(data_root, img['img_path']),
                                  cam2img=np.asarray(img['cam2img']),
                                  lidar2cam=np.asarray(img['lidar2cam']))
                        for cam, img in info['images'].items()},
                ego2global=np.asarray(info['ego2global']),
                lidar2ego=np.asarray(info['lidar_points']['lidar2ego']),
                timestamp=float(info['timestamp']), scene=info.get('scene'),
                token=info.get('token'), sample_idx=info.get('sample_idx', 0))


class AsyncDepthInferencer(BaseInferencer):
    """Detections for camera frames, past LiDAR from a traversal map.

    Args:
        model (str or Config): Config path or config (what
            :func:`~asyncdepth_plugin.engine.load_config` returns).
        weights (str): Checkpoint (loaded strictly).
        map_dir (str or TraversalMap, optional): The map; needed by AsyncDepth configs.
            A path is a local folder or a URI of any :mod:`mmengine.fileio` backend.
        device (str, optional): Defaults to CUDA when visible, else CPU.
        show_progress (bool): Progress bar in ``__call__``. Defaults to False.
        backend_args (dict, optional): Arguments of the storage backend the map (given as
            a path) is read through, as mmdet3d's loaders take them. Defaults to None:
            those of the config's ``LoadPastTraversals`` step (``backend_args``), else
            the backend inferred from the path.
    """

    preprocess_kwargs: set = set()
    forward_kwargs: set = set()
    visualize_kwargs: set = set()
    postprocess_kwargs: set = set()

    def __init__(self, model: Union[str, Config], weights: str,
                 map_dir: Optional[Union[str, TraversalMap]] = None,
                 device: Optional[str] = None, show_progress: bool = False,
                 backend_args: Optional[dict] = None) -> None:
        if isinstance(model, str):
            from ..engine.config_loading import load_config
            model = load_config(model)
        self._map_arg = map_dir
        self._map_backend_args = backend_args
        super().__init__(model=model, weights=weights, device=device or default_device(),
                         scope=model.get('default_scope', 'mmdet3d'),
                         show_progress=show_progress)
        self.classes = tuple(model.test_dataloader.dataset.get('metainfo', {}).get(
            'classes', ()))

    def _init_model(self, cfg: Config, weights: Optional[str], device: str) -> torch.nn.Module:
        if not weights:
            raise ValueError('AsyncDepthInferencer needs a checkpoint (weights)')
        return load_model(cfg, weights, device)

    def _init_collate(self, cfg: Config):
        return pseudo_collate

    def _init_visualizer(self, cfg: Config):
        return None                         # apis/drive.py draws (visualization/drive.py)

    def _init_pipeline(self, cfg: Config) -> Compose:
        init_default_scope(cfg.get('default_scope', 'mmdet3d'))
        ds = cfg.test_dataloader.dataset
        steps = copy.deepcopy(list(ds.pipeline))
        self.mono = is_mono_pipeline(steps)
        self.box_type_3d = CameraInstance3DBoxes if self.mono else LiDARInstance3DBoxes
        self.box_mode_3d = Box3DMode.CAM if self.mono else Box3DMode.LIDAR
        self.uses_map = False
        for i, t in enumerate(steps):
            if t.get('type') in ('LoadPastTraversals', 'asyncdepth_plugin.LoadPastTraversals'):
                if t.get('select', 'first') != 'first':
                    raise ValueError('the test pipeline draws traversals at random '
                                     "(select='random'): an inferencer needs 'first'")
                if self._map_arg is None:
                    raise ValueError('this config uses past traversals (LoadPastTraversals): '
                                     'give a traversal map (map_dir)')
                args = self._map_backend_args
                if args is None:
                    args = t.get('backend_args')
                tmap = self._map_arg if isinstance(self._map_arg, TraversalMap) else \
                    TraversalMap(self._map_arg, backend_args=args)
                steps[i] = dict(type='MapPastTraversals', map_dir=tmap,
                                num_traversals=t.get('num_traversals', 5),
                                fill=t.get('fill', 'mask'))
                self.uses_map = True
        return Compose(steps)

    # ------------------------------------------------------------------ inputs
    def _samples(self, frame: dict) -> List[dict]:
        """The pipeline inputs of one frame (one per camera for monocular configs): the
        dataset's own frame-to-sample step on the frame as an info entry."""
        for key in ('images', 'ego2global', 'lidar2ego', 'timestamp'):
            if key not in frame:
                raise KeyError(f'inferencer input {frame.get("token", "")!r} lacks {key!r}')
        info = dict(images={cam: dict(img, cam2img=np.asarray(img['cam2img']).tolist(),
                                      lidar2cam=np.asarray(img['lidar2cam']).tolist())
                            for cam, img in frame['images'].items()},
                    ego2global=np.asarray(frame['ego2global'], np.float64).tolist(),
                    lidar_points=dict(lidar2ego=np.asarray(frame['lidar2ego'],
                                                           np.float64).tolist()),
                    timestamp=float(frame['timestamp']), scene=frame.get('scene'),
                    token=frame.get('token'), sample_idx=frame.get('sample_idx', 0))
        samples = frame_samples(info, self.mono)
        for s in samples:
            s.update(box_type_3d=self.box_type_3d, box_mode_3d=self.box_mode_3d)
        return samples

    def _run_pipeline(self, sample: dict, timing: Dict[str, float], chosen: dict) -> dict:
        for t in self.pipeline.transforms:
            start = time.perf_counter()
            sample = t(sample)
            stage = _STAGES.get(type(t).__name__, 'pipeline')
            timing[stage] += time.perf_counter() - start
            if sample is None:
                raise ValueError(f'{type(t).__name__} dropped the sample')
            if stage == 'query' and not chosen:
                chosen['traversals'] = sample['past_traversals']
                pts = [p for p, m in zip(sample['past_points'], sample['past_mask']) if m]
                chosen['points'] = np.concatenate(pts) if pts else np.zeros((0, 3), np.float32)
        return sample

    def preprocess(self, inputs: List[dict], batch_size: int = 1, **kwargs):
        """Per frame: (its inputs, the packed samples, their cameras (monocular), the
        traversals the map chose, the stage timings so far)."""
        for frame in inputs:
            timing, chosen = defaultdict(float), {}
            samples = self._samples(frame)
            cams = [s.get('cam_name') for s in samples]
            packed = [self._run_pipeline(s, timing, chosen) for s in samples]
            yield frame, packed, cams, chosen, timing

    @torch.no_grad()
    def forward(self, inputs, **kwargs) -> List[dict]:
        frame, packed, cams, chosen, timing = inputs
        start = time.perf_counter()
        # one sample per step, as the test dataloaders batch them (a batch of a frame's
        # cameras would give the same boxes up to float rounding, not bit for bit)
        preds = [p for one in packed for p in self.model.test_step(pseudo_collate([one]))]
        if torch.cuda.is_available():
            torch.cuda.synchronize()
        timing['model'] += time.perf_counter() - start
        return [dict(frame=frame, preds=preds, cams=cams, traversals=chosen,
                     timing=dict(timing))]

    def __call__(self, inputs: Union[dict, Sequence[dict]], return_datasamples: bool = False,
                 batch_size: int = 1, return_past_points: bool = False, **kwargs) -> dict:
        """Detections for one frame (a dict) or several (a list); with
        ``return_past_points``, each frame's result also holds ``past_points`` (P, 3), the
        map's points in the current LiDAR frame."""
        if isinstance(inputs, dict):
            inputs = [inputs]
        results = []
        for item in self.preprocess(list(inputs)):
            results.extend(self.forward(item))
        out = self.postprocess(results, None, return_datasamples)
        if return_past_points:
            for r, p in zip(out['predictions'], results):
                r['past_points'] = p['traversals'].get('points', np.zeros((0, 3), np.float32))
        return out

    def visualize(self, inputs, preds, **kwargs):
        return None

    # ------------------------------------------------------------------ outputs
    def postprocess(self, preds: List[dict], visualization=None,
                    return_datasample: bool = False, **kwargs) -> dict:
        """``predictions``: one dict per frame (module docstring); with
        ``return_datasample``, also the model's data samples (``datasamples``)."""
        out = dict(predictions=[self._frame_result(p) for p in preds], visualization=None)
        if return_datasample:
            out['datasamples'] = [p['preds'] for p in preds]
        return out

    def _frame_result(self, p: dict) -> dict:
        frame = p['frame']
        lidar, camb, scores, labels, which = [], [], [], [], []
        for cam, ds in zip(p['cams'], p['preds']):
            inst = ds.pred_instances_3d
            boxes = inst.bboxes_3d
            if self.mono:
                l2c = np.asarray(frame['images'][cam]['lidar2cam'], np.float64)
                t_cam = boxes.tensor[:, :7].detach().cpu().double()
                lid = boxes.convert_to(Box3DMode.LIDAR, rt_mat=torch.as_tensor(
                    np.linalg.inv(l2c), dtype=boxes.tensor.dtype,
                    device=boxes.tensor.device)).tensor[:, :7].detach().cpu().double()
                which += [cam] * len(t_cam)
            else:
                boxes = LiDARInstance3DBoxes(boxes.tensor[:, :7].detach().cpu())   # float32
                lid = boxes.tensor.double()
                cam_of = self._camera_of(lid, frame)
                t_cam = torch.zeros_like(lid)
                for cam in set(cam_of):
                    sel = torch.as_tensor([c == cam for c in cam_of])
                    l2c = torch.as_tensor(np.asarray(frame['images'][cam]['lidar2cam'],
                                                     np.float32))
                    t_cam[sel] = boxes[sel].convert_to(Box3DMode.CAM,
                                                       rt_mat=l2c).tensor[:, :7].double()
                which += cam_of
            lidar.append(lid)
            camb.append(t_cam)
            scores.append(inst.scores_3d.detach().cpu())
            labels.append(inst.labels_3d.detach().cpu())
        cat = lambda xs, w: torch.cat(xs).numpy() if xs else np.zeros((0, w))  # noqa: E731
        return dict(token=frame.get('token'), timestamp=float(frame['timestamp']),
                    bboxes_3d_lidar=cat(lidar, 7), bboxes_3d_cam=cat(camb, 7),
                    scores_3d=cat(scores, 0).reshape(-1),
                    labels_3d=cat(labels, 0).reshape(-1).astype(np.int64), cams=which,
                    traversals=p['traversals'].get('traversals', []),
                    latency_ms={k: 1e3 * v for k, v in p['timing'].items()})

    @staticmethod
    def _camera_of(lidar_boxes: torch.Tensor, frame: dict) -> List[str]:
        """Per box, the camera whose optical axis is closest to the direction of its
        centre."""
        cams = list(frame['images'])
        if not len(lidar_boxes):
            return []
        centres = lidar_boxes[:, :3].numpy().copy()
        centres[:, 2] += lidar_boxes[:, 5].numpy() / 2
        h = np.concatenate([centres, np.ones((len(centres), 1))], 1)
        cos = []
        for cam in cams:
            c = h @ np.asarray(frame['images'][cam]['lidar2cam'], np.float64).T
            cos.append(c[:, 2] / np.maximum(np.linalg.norm(c[:, :3], axis=1), 1e-9))
        return [cams[i] for i in np.argmax(np.stack(cos), axis=0)]
