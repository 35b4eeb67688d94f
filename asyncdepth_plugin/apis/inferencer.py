"""AsyncDepthInferencer: a trained detector on a car's cameras, with past LiDAR from a map.

An mmdet3d inferencer (``Base3DInferencer``, registered in mmdet3d's ``INFERENCERS`` as
``'AsyncDepthInferencer'`` and ``'asyncdepth-det3d'``): ``preprocess`` (the config's test
pipeline, ``batch_size`` frames at a time) -> ``forward`` (``model.test_step``,
``batch_size`` samples per step) -> ``visualize`` (one picture per frame by
:class:`~asyncdepth_plugin.visualization.AsyncDepthLocalVisualizer`) -> ``postprocess``
(``pred_out_dir``: one JSON file per frame, as mmdet3d writes them); keyword arguments are
dispatched by the ``*_kwargs`` sets (``out_dir`` sets both output folders). The pipeline is
the config's test pipeline with ``LoadPastTraversals`` (the offline index's choice, read
from the traversal store) replaced by ``MapPastTraversals`` (the map's answer for the pose
and the time), so a frame whose map answer equals the index's gives exactly what
``tools/test.py`` gives. The frame becomes the pipeline's samples by the dataset's own step
(:func:`~asyncdepth_plugin.datasets.frame_samples.frame_samples`).

One input is one frame::

    dict(images={'CAM_FRONT': dict(img_path=..., cam2img=(3x3 or 4x4), lidar2cam=(4x4)),
                 ...},
         ego2global=(4x4), lidar2ego=(4x4), timestamp=seconds,
         scene='drive name, optional: never its own history', token='optional')

Monocular configs (FCOS3D, ``load_type='mv_image_based'``) run each camera as a sample,
multi-view configs (Lift-Splat) the whole frame. Baseline configs need no map. A pose or a
timestamp that is not finite is refused, naming the frame; a call where frames got no
traversal from the map logs a warning with the count (``check_drive`` compares a whole
drive with the map's extent and time span before it runs).

Output per frame (``postprocess``): ``bboxes_3d_lidar`` (K, 7) (x, y, z bottom centre,
dx, dy, dz, yaw; LiDAR frame), ``bboxes_3d_cam`` (K, 7) in the frame of camera
``cams[k]`` (monocular: the camera that saw the box; multi-view: the camera whose optical
axis is closest to the box centre's direction), ``scores_3d`` (K,), ``labels_3d`` (K,),
``cams`` (K,), ``traversals`` (the map's choice), ``num_traversals`` (how many),
``latency_ms`` (``query``, ``render``, ``model``, ``pipeline`` (the other transforms)).
"""
import copy
import os.path as osp
import time
from collections import defaultdict
from typing import Dict, Iterator, List, Optional, Sequence, Union

import cv2
import mmcv
import numpy as np
import torch
from mmdet3d.apis.inferencers import Base3DInferencer
from mmdet3d.registry import DATASETS, INFERENCERS, MODELS
from mmdet3d.structures import Box3DMode, CameraInstance3DBoxes, LiDARInstance3DBoxes
from mmengine.config import Config
from mmengine.dataset import Compose, pseudo_collate
from mmengine.logging import print_log
from mmengine.registry import init_default_scope
from mmengine.runner.checkpoint import CheckpointLoader, load_state_dict

from ..datasets.frame_samples import frame_samples, is_mono_pipeline
from ..datasets.traversals.map import TraversalMap
from ..engine.checkpoint_match import (
    CheckpointMismatchError,
    compare_state_dicts,
    describe_mismatch,
)
from ..engine.model_loading import default_device
from ..utils import atomic_write, dump_atomic
from ..visualization.visualizer import AsyncDepthLocalVisualizer

__all__ = ['AsyncDepthInferencer', 'frame_input', 'check_frame', 'jsonable_prediction']

_STAGES = {'MapPastTraversals': 'query', 'AsyncDepthRenderer': 'render'}
_GREEN = (60, 220, 60)


def frame_input(info: dict, data_root: str = '') -> dict:
    """An inferencer input from an info-file frame (tools/create_data.py): the cameras'
    records (image paths under ``data_root``, calibration), pose, time and drive name."""
    return dict(images={cam: dict(img, img_path=osp.join(data_root, img['img_path']),
                                  cam2img=np.asarray(img['cam2img']),
                                  lidar2cam=np.asarray(img['lidar2cam']))
                        for cam, img in info['images'].items()},
                ego2global=np.asarray(info['ego2global']),
                lidar2ego=np.asarray(info['lidar_points']['lidar2ego']),
                timestamp=float(info['timestamp']), scene=info.get('scene'),
                token=info.get('token'), sample_idx=info.get('sample_idx', 0))


def _frame_name(frame: dict) -> str:
    return repr(frame.get('token') if frame.get('token') is not None
                else frame.get('sample_idx'))


def check_frame(frame: dict) -> None:
    """Refuse an input frame without the keys the pipeline needs or with a pose or a
    timestamp that is not finite (a NaN pose would query the map and project points
    with NaN), naming the frame."""
    for key in ('images', 'ego2global', 'lidar2ego', 'timestamp'):
        if key not in frame:
            raise KeyError(f'inferencer input {_frame_name(frame)} lacks {key!r}')
    for key in ('ego2global', 'lidar2ego', 'timestamp'):
        v = np.asarray(frame[key], np.float64)
        if not np.all(np.isfinite(v)):
            raise ValueError(f'frame {_frame_name(frame)}: {key} is not finite ({v.tolist()})')
    for cam, img in frame['images'].items():
        for key in ('cam2img', 'lidar2cam'):
            if not np.all(np.isfinite(np.asarray(img[key], np.float64))):
                raise ValueError(f'frame {_frame_name(frame)}: {key} of camera {cam!r} is '
                                 'not finite')


@INFERENCERS.register_module(name=['AsyncDepthInferencer', 'asyncdepth-det3d'])
class AsyncDepthInferencer(Base3DInferencer):
    """Detections for camera frames, past LiDAR from a traversal map.

    Built directly, or by name from the registry once ``asyncdepth_plugin.apis`` is
    imported: ``INFERENCERS.build(dict(type='asyncdepth-det3d',
    _scope_='asyncdepth_plugin', model=..., weights=..., map_dir=...))`` (mmdet3d 1.4's own
    ``INFERENCERS`` first imports ``mmdet3d.api.inferencers``, a module that does not
    exist, so a lookup in the mmdet3d scope fails before it reaches any entry; the
    plugin's scope finds mmdet3d's entries).

    Args:
        model (str or Config): Config path or config (what
            :func:`~asyncdepth_plugin.engine.load_config` returns).
        weights (str): Checkpoint; one of another model (e.g. the baseline's on the
            AsyncDepth config) is refused naming its path and the key groups that differ,
            as ``tools/test.py`` refuses it.
        map_dir (str or TraversalMap, optional): The map; needed by AsyncDepth configs.
            A path is a local folder or a URI of any :mod:`mmengine.fileio` backend.
        device (str, optional): Defaults to CUDA when visible, else CPU.
        show_progress (bool): Progress bar in ``__call__``. Defaults to False.
        backend_args (dict, optional): Arguments of the storage backend the map (given as
            a path) is read through, as mmdet3d's loaders take them. Defaults to None:
            those of the config's ``LoadPastTraversals`` step (``backend_args``), else
            the backend inferred from the path.
        scope (str, optional): The registry scope. Defaults to the config's
            ``default_scope`` (mmdet3d).
        palette (str): As ``Base3DInferencer``. Defaults to 'none'.
        warn_without_traversals (bool): Log a warning with the count at the end of a call
            in which frames got no traversal from the map. Defaults to True (a caller
            that runs frame by frame counts them itself, as ``run_drive`` does).
    """

    preprocess_kwargs: set = {'cam_type'}
    forward_kwargs: set = set()
    visualize_kwargs: set = {'return_vis', 'show', 'wait_time', 'draw_pred', 'pred_score_thr',
                             'img_out_dir', 'no_save_vis', 'cam_type_dir'}
    postprocess_kwargs: set = {'print_result', 'pred_out_dir', 'return_datasample',
                               'no_save_pred', 'return_past_points', 'score_thr'}

    def __init__(self, model: Union[str, Config], weights: str,
                 map_dir: Optional[Union[str, TraversalMap]] = None,
                 device: Optional[str] = None, show_progress: bool = False,
                 backend_args: Optional[dict] = None, scope: Optional[str] = None,
                 palette: str = 'none', warn_without_traversals: bool = True) -> None:
        if isinstance(model, str):
            from ..engine.config_loading import load_config
            model = load_config(model)
        self._map_arg = map_dir
        self.warn_without_traversals = warn_without_traversals
        self._map_backend_args = backend_args
        self.weights = weights
        super().__init__(model=model, weights=weights, device=device or default_device(),
                         scope=scope or model.get('default_scope', 'mmdet3d'),
                         palette=palette)
        self.show_progress = show_progress
        self.num_visualized_imgs = 0
        self.classes = tuple(self.model.dataset_meta.get('classes', ()))

    # ------------------------------------------------------------------ building
    def _init_model(self, cfg: Config, weights: Optional[str], device: str) -> torch.nn.Module:
        """The config's model with ``weights`` loaded strictly, after the same check as
        ``tools/test.py`` (:mod:`~asyncdepth_plugin.engine.checkpoint_match`);
        ``dataset_meta`` from the config's test dataset."""
        if not weights:
            raise ValueError('AsyncDepthInferencer needs a checkpoint (weights)')
        if not osp.isfile(weights):
            raise FileNotFoundError(f'checkpoint {weights!r} not found')
        init_default_scope(cfg.get('default_scope', 'mmdet3d'))
        model = MODELS.build(copy.deepcopy(cfg.model))
        ckpt = CheckpointLoader.load_checkpoint(weights, map_location='cpu')
        state = ckpt.get('state_dict', ckpt)
        missing, unexpected, shapes = compare_state_dicts(model.state_dict(), state)
        if missing or unexpected or shapes:
            raise CheckpointMismatchError(
                f'checkpoint {weights} is not a checkpoint of this model '
                f'({type(model).__name__} of {cfg.filename or "the config"}): '
                f'{describe_mismatch(missing, unexpected, shapes)}. Is it the checkpoint of '
                'the other config (baseline vs AsyncDepth)?')
        state = {k[len('module.'):] if k.startswith('module.') else k: v
                 for k, v in state.items()}
        load_state_dict(model, state, strict=True, logger='current')
        ds_cfg = copy.deepcopy(cfg.test_dataloader.dataset)
        ds_cfg['lazy_init'] = True
        meta = dict(DATASETS.build(ds_cfg).metainfo)
        model.dataset_meta = {k: meta[k] for k in ('classes', 'palette') if k in meta}
        model.cfg = cfg
        return model.to(device).eval()

    def _init_collate(self, cfg: Config):
        return pseudo_collate

    def _init_visualizer(self, cfg: Config) -> AsyncDepthLocalVisualizer:
        vis_cfg = dict(cfg.get('visualizer', {}))
        vis_cfg.pop('type', None)
        name = f'asyncdepth_inferencer_{id(self)}'
        vis = AsyncDepthLocalVisualizer.get_instance(
            name, **{k: v for k, v in vis_cfg.items() if k not in ('name', 'vis_backends')})
        vis.dataset_meta = self.model.dataset_meta
        return vis

    def _init_pipeline(self, cfg: Config) -> Compose:
        init_default_scope(cfg.get('default_scope', 'mmdet3d'))
        ds = cfg.test_dataloader.dataset
        steps = copy.deepcopy(list(ds.pipeline))
        self.mono = is_mono_pipeline(steps)
        self.box_type_3d = CameraInstance3DBoxes if self.mono else LiDARInstance3DBoxes
        self.box_mode_3d = Box3DMode.CAM if self.mono else Box3DMode.LIDAR
        self.uses_map = False
        self.map = None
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
                self.map = tmap
        return Compose(steps)

    # ------------------------------------------------------------------ the map
    def check_drive(self, frames: Sequence[dict], drive: str = 'the drive') -> Dict[str, int]:
        """Compare a drive's frames (inputs) with the map's extent and time span before
        running it: refuse non-finite poses and times (naming the frame), refuse a drive
        that the map cannot answer on any frame (another place, or a time before every
        mapped drive), warn with counts when it cannot answer on some.

        Returns:
            dict: ``frames``, ``outside`` (frames farther than ``max_dist`` from the
            mapped area), ``before`` (frames recorded before the first mapped keyframe).
            Zeros for a config without a map.

        Raises:
            ValueError: naming the map, its extent and time span, and the drive's.
        """
        for f in frames:
            check_frame(f)
        n = len(frames)
        if not self.uses_map or not n:
            return dict(frames=n, outside=0, before=0)
        xy = np.stack([np.asarray(f['ego2global'], np.float64)[:2, 3] for f in frames])
        ts = np.asarray([float(f['timestamp']) for f in frames])
        cov = self.map.coverage(xy, ts)
        outside, before = int((~cov['inside']).sum()), int((~cov['after']).sum())
        ext, span = self.map.extent(), self.map.time_span()
        where = (f'the map {self.map.map_dir} covers x {ext[0]:.0f}..{ext[2]:.0f} m, '
                 f'y {ext[1]:.0f}..{ext[3]:.0f} m, times {span[0]:.1f}..{span[1]:.1f} s'
                 if ext is not None else f'the map {self.map.map_dir} is empty')
        drive_at = (f'{drive} is at x {xy[:, 0].min():.0f}..{xy[:, 0].max():.0f} m, '
                    f'y {xy[:, 1].min():.0f}..{xy[:, 1].max():.0f} m, times '
                    f'{ts.min():.1f}..{ts.max():.1f} s')
        if not (cov['inside'] & cov['after']).any():
            raise ValueError(f'no frame of {drive} can get a past traversal from the map: '
                             f'{where}; {drive_at}. Is the map of this place (and of drives '
                             'recorded before this one)? Build it with tools/build_map.py')
        if outside or before:
            print_log(f'{drive}: {outside} of {n} frames are outside the mapped area and '
                      f'{before} of {n} were recorded before the first mapped drive: they '
                      f'get no past traversal ({where}; {drive_at})', logger='current',
                      level=30)
        return dict(frames=n, outside=outside, before=before)

    # ------------------------------------------------------------------ inputs
    def _inputs_to_list(self, inputs: Union[dict, Sequence[dict]], **kwargs) -> List[dict]:
        return [inputs] if isinstance(inputs, dict) else list(inputs)

    def _samples(self, frame: dict) -> List[dict]:
        """The pipeline inputs of one frame (one per camera for monocular configs): the
        dataset's own frame-to-sample step on the frame as an info entry."""
        check_frame(frame)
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

    def preprocess(self, inputs: List[dict], batch_size: int = 1, **kwargs
                   ) -> Iterator[List[tuple]]:
        """Chunks of up to ``batch_size`` frames, each frame as (its input, the packed
        samples, their cameras (monocular), the traversals the map chose, the stage
        timings so far)."""
        if int(batch_size) < 1:
            raise ValueError(f'batch_size must be >= 1, got {batch_size!r}')
        chunk = []
        for frame in inputs:
            timing, chosen = defaultdict(float), {}
            samples = self._samples(frame)
            cams = [s.get('cam_name') for s in samples]
            packed = [self._run_pipeline(s, timing, chosen) for s in samples]
            chunk.append((frame, packed, cams, chosen, timing))
            if len(chunk) == batch_size:
                yield chunk
                chunk = []
        if chunk:
            yield chunk

    @torch.no_grad()
    def forward(self, inputs: List[tuple], batch_size: int = 1, **kwargs) -> List[dict]:
        """The model on a chunk's samples, ``batch_size`` samples per ``test_step``
        (1, the default, is how the test dataloaders batch them: bit for bit the boxes of
        ``tools/test.py``; larger batches agree up to float rounding). The model time is
        shared among the chunk's frames by their number of samples."""
        flat = [(i, one) for i, item in enumerate(inputs) for one in item[1]]
        start = time.perf_counter()
        preds: List[list] = [[] for _ in inputs]
        for a in range(0, len(flat), batch_size):
            part = flat[a:a + batch_size]
            for (i, _), p in zip(part, self.model.test_step(pseudo_collate([o for _, o in part]))):
                preds[i].append(p)
        if torch.cuda.is_available():
            torch.cuda.synchronize()
        elapsed = time.perf_counter() - start
        out = []
        for (frame, packed, cams, chosen, timing), p in zip(inputs, preds):
            timing['model'] += elapsed * len(packed) / max(len(flat), 1)
            out.append(dict(frame=frame, preds=p, cams=cams, traversals=chosen,
                            timing=dict(timing)))
        return out

    def __call__(self, inputs: Union[dict, Sequence[dict]], batch_size: int = 1,
                 return_datasamples: bool = False, **kwargs) -> dict:
        """Detections for one frame (a dict) or several (a list).

        Args:
            inputs: Frames (module docstring).
            batch_size (int): Frames per pipeline chunk and samples per model step.
            return_datasamples (bool): Also return the model's data samples
                (``datasamples``).
            **kwargs: Dispatched by the ``*_kwargs`` sets: ``out_dir`` (pictures in
                ``out_dir/vis_camera/``, predictions in ``out_dir/preds/``),
                ``pred_out_dir``, ``img_out_dir``, ``show``, ``return_vis``,
                ``pred_score_thr`` (boxes drawn), ``score_thr`` (boxes returned and
                written; default all), ``cam_type`` (the camera drawn; default the
                first), ``return_past_points`` (each frame's result also holds
                ``past_points`` (P, 3), the map's points in the current LiDAR frame),
                ``no_save_pred``, ``no_save_vis``, ``print_result``.

        Returns:
            dict: ``predictions`` (one dict per frame), ``visualization`` (pictures
            with ``return_vis``, else an empty list).
        """
        pre_kw, fwd_kw, vis_kw, post_kw = self._dispatch_kwargs(**kwargs)
        cam = pre_kw.pop('cam_type', '')
        if cam:
            vis_kw['cam_type_dir'] = cam
        frames = self._inputs_to_list(inputs)
        out = dict(predictions=[], visualization=[])
        if return_datasamples:
            out['datasamples'] = []
        for chunk in self.preprocess(frames, batch_size=batch_size, **pre_kw):
            preds = self.forward(chunk, batch_size=batch_size, **fwd_kw)
            vis = self.visualize([c[0] for c in chunk], preds, **vis_kw)
            res = self.postprocess(preds, vis, return_datasamples, **post_kw)
            out['predictions'].extend(res['predictions'])
            out['visualization'].extend(res['visualization'] or [])
            if return_datasamples:
                out['datasamples'].extend(res['datasamples'])
        self._warn_without_traversals(out['predictions'])
        return out

    def _warn_without_traversals(self, predictions: List[dict]) -> None:
        if not (self.uses_map and self.warn_without_traversals and predictions):
            return
        none = sum(1 for p in predictions if p['num_traversals'] == 0)
        if none:
            print_log(f'{none} of {len(predictions)} frames had no past traversal from the '
                      f'map {self.map.map_dir}: is the map of this place (and of drives '
                      'recorded before these frames)?', logger='current', level=30)

    # ------------------------------------------------------------------ outputs
    def visualize(self, inputs: List[dict], preds: List[dict], return_vis: bool = False,
                  show: bool = False, wait_time: float = 0., draw_pred: bool = True,
                  pred_score_thr: float = 0.3, img_out_dir: str = '',
                  no_save_vis: bool = False, cam_type_dir: str = '',
                  **kwargs) -> Optional[List[np.ndarray]]:
        """One picture per frame (image with boxes | past depth | BEV) of camera
        ``cam_type_dir`` (default: the first), written to
        ``img_out_dir/vis_camera/<token>.png`` unless ``no_save_vis``; returned with
        ``return_vis``."""
        if no_save_vis:
            img_out_dir = ''
        if not (return_vis or show or img_out_dir):
            return None
        pictures = []
        for frame, p in zip(inputs, preds):
            cam = cam_type_dir or next(iter(frame['images']))
            if cam not in frame['images']:
                raise ValueError(f'camera {cam!r} not in {sorted(frame["images"])}')
            img = mmcv.imread(frame['images'][cam]['img_path'], channel_order='rgb')
            if img is None:
                raise FileNotFoundError(f'image {frame["images"][cam]["img_path"]} '
                                        'unreadable')
            r = self._frame_result(p)
            keep = r['scores_3d'] >= pred_score_thr if draw_pred else \
                np.zeros(len(r['scores_3d']), bool)
            l2c = np.asarray(frame['images'][cam]['lidar2cam'], np.float64)
            boxes = LiDARInstance3DBoxes(torch.as_tensor(r['bboxes_3d_lidar'][keep],
                                                         dtype=torch.float32).reshape(-1, 7))
            boxes = boxes.convert_to(Box3DMode.CAM, rt_mat=torch.as_tensor(l2c,
                                                                           dtype=torch.float32))
            n = r['num_traversals']
            drawn = self.visualizer.draw_panels(
                img, np.asarray(frame['images'][cam]['cam2img']), [(boxes, _GREEN)],
                past_points=p['traversals'].get('points'), lidar2cam=l2c,
                caption=f'{frame.get("scene") or ""} t={float(frame["timestamp"]):.1f}s '
                        f'traversals={n}',
                depth_caption=f'{n} past traversal{"s" if n != 1 else ""} (map)')
            if show:
                self.visualizer.show(drawn, win_name=str(frame.get('token')),
                                     wait_time=wait_time)
            if img_out_dir:
                name = str(frame.get('token') or f'{self.num_visualized_imgs:08d}')
                path = osp.join(img_out_dir, 'vis_camera', f'{name}.png')
                encoded = cv2.imencode('.png', np.ascontiguousarray(drawn[..., ::-1]))[1]
                atomic_write(path, lambda fo, b=encoded.tobytes(): fo.write(b))
            self.num_visualized_imgs += 1
            pictures.append(drawn)
        return pictures if return_vis else None

    def postprocess(self, preds: List[dict], visualization: Optional[List[np.ndarray]] = None,
                    return_datasample: bool = False, print_result: bool = False,
                    no_save_pred: bool = False, pred_out_dir: str = '',
                    return_past_points: bool = False, score_thr: float = 0.0,
                    **kwargs) -> dict:
        """``predictions``: one dict per frame (module docstring), the boxes from
        ``score_thr`` up; with ``pred_out_dir`` each also written to
        ``pred_out_dir/preds/<token>.json`` (written then renamed); with
        ``return_datasample``, also the model's data samples (``datasamples``)."""
        if no_save_pred:
            pred_out_dir = ''
        results = []
        for p in preds:
            r = self._select(self._frame_result(p), score_thr)
            if pred_out_dir:
                name = str(r.get('token') or f'{self.num_predicted_frames:08d}')
                dump_atomic(jsonable_prediction(r), osp.join(pred_out_dir, 'preds', f'{name}.json'))
            self.num_predicted_frames += 1
            if return_past_points:
                r['past_points'] = p['traversals'].get('points', np.zeros((0, 3), np.float32))
            results.append(r)
        out = dict(predictions=results, visualization=visualization)
        if return_datasample:
            out['datasamples'] = [p['preds'] for p in preds]
        if print_result:
            print(out['predictions'])
        return out

    @staticmethod
    def _select(r: dict, score_thr: float) -> dict:
        if score_thr <= 0:
            return r
        keep = r['scores_3d'] >= score_thr
        for k in ('bboxes_3d_lidar', 'bboxes_3d_cam', 'scores_3d', 'labels_3d'):
            r[k] = r[k][keep]
        r['cams'] = [c for c, k in zip(r['cams'], keep) if k]
        return r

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
                    num_traversals=len(p['traversals'].get('traversals', [])),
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


def jsonable_prediction(pred: dict) -> dict:
    """A prediction as JSON takes it (arrays as lists; the past points left out)."""
    out = {}
    for k, v in pred.items():
        if k == 'past_points':
            continue
        out[k] = v.tolist() if isinstance(v, np.ndarray) else v
    return out
