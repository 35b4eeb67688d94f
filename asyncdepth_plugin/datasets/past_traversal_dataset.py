"""Det3DDataset with past traversals, multi-view or monocular; and the two datasets.

Each sample's ``past_traversals`` (from tools/create_data.py) reaches the pipeline with the
path of the traversal store, so a transform (LoadPastTraversals) can load the points.

``load_type``:
- ``'frame_based'``: one sample per frame with all cameras (Lift-Splat style);
- ``'mv_image_based'``: one sample per camera (FCOS3D style): ``images`` holds that camera
  only, ``instances`` are its ``cam_instances`` (camera-frame boxes), ``sample_idx`` is
  the frame's (the metric merges a frame's cameras by it), ``cam_name`` names the camera.

In test mode a sample is never replaced by another one (mmengine's BaseDataset raises
instead of refetching; ``filter_empty_gt`` only acts in training). In training, with the
``ResumableSampler`` of the configs, a sample's random augmentation and the replacement of
a sample without boxes are drawn from its place in the sampler's stream (seed, epoch,
position), so a resumed run trains on exactly the samples of the uninterrupted one
(:mod:`..utils.sample_rng`).

``min_lidar_pts`` drops training targets that the keyframe's LiDAR scan has fewer points
in (mmdet3d's ``use_valid_flag`` idea, for both load types): LiDAR-labelled datasets seldom
annotate an object no LiDAR point fell on, SynthTown annotates every object in range, even
one hidden behind another car, and the evaluation does not count those (nuScenes'
``filter_eval_boxes``).
"""
import os.path as osp
from typing import List, Optional, Union

import numpy as np
from mmdet3d.datasets import Det3DDataset
from mmdet3d.registry import DATASETS
from mmdet3d.structures import CameraInstance3DBoxes, LiDARInstance3DBoxes
from mmengine import fileio

from ..structures import enough_lidar_points
from ..utils.sample_rng import replacement_rng, sample_rngs, stream_key
from .frame_samples import MONO_LOADERS, frame_samples
from .info_checks import (
    check_info_dataset,
    check_traversal_count,
    image_error,
    image_problems,
    log_traversal_counts,
    traversal_counts,
)

__all__ = ['PastTraversalDataset', 'LyftResplitDataset', 'Ithaca365Dataset']


class PastTraversalDataset(Det3DDataset):
    """Base of the AsyncDepth datasets.

    An info file whose ``metainfo.dataset`` is not the class's ``INFO_DATASET`` is
    refused when it is loaded; the samples without any past traversal are counted
    (``traversal_counts``) and logged (:mod:`.info_checks`).

    Args:
        load_type (str): 'frame_based' or 'mv_image_based'. Defaults to 'frame_based'.
        traversal_store (str, optional): Folder of the traversal store; defaults to the
            info file's ``metainfo.store_dir`` next to the info file.
        min_lidar_pts (int): In training, instances (``cam_instances`` in
            ``mv_image_based`` mode) with fewer ``num_lidar_pts`` are dropped; unknown
            counts (-1) are kept, as the evaluation keeps them. Defaults to 0: every
            instance, as mmdet3d's datasets.
        **kwargs: Det3DDataset arguments (``data_root`` = the raw dataset root, where the
            sensor file names of the infos are relative to).
    """

    #: the ``metainfo.dataset`` of the info files this class reads (None: any)
    INFO_DATASET: Optional[str] = None

    def __init__(self, load_type: str = 'frame_based', traversal_store: Optional[str] = None,
                 min_lidar_pts: int = 0, **kwargs) -> None:
        if load_type not in ('frame_based', 'mv_image_based'):
            raise ValueError(f"load_type must be 'frame_based' or 'mv_image_based', got "
                             f'{load_type!r}')
        if int(min_lidar_pts) != min_lidar_pts or min_lidar_pts < 0:
            raise ValueError(f'min_lidar_pts must be an integer >= 0, got {min_lidar_pts!r}')
        self.min_lidar_pts = int(min_lidar_pts)
        mono = [t.get('type') for t in kwargs.get('pipeline') or []
                if isinstance(t, dict) and t.get('type') in MONO_LOADERS]
        if load_type == 'frame_based' and mono:
            raise ValueError(f"{mono[0]} loads one camera per sample (monocular detectors such "
                             "as FCOS3D, SMOKE): use load_type='mv_image_based'; "
                             "'frame_based' gives every camera of a frame (Lift-Splat)")
        self.load_type = load_type
        self._store_arg = traversal_store
        self._pipeline_cfg = list(kwargs.get('pipeline') or [])
        self._info_checked = False
        kwargs.setdefault('modality', dict(use_lidar=True, use_camera=True))
        kwargs.setdefault('data_prefix', dict(pts='', img=''))
        if load_type == 'mv_image_based':
            kwargs.setdefault('box_type_3d', 'Camera')
        super().__init__(**kwargs)

    def _store_dir(self):
        if self._store_arg is not None:
            return self._store_arg
        return osp.join(osp.dirname(self.ann_file),
                        self.metainfo.get('store_dir', 'traversal_store'))

    def load_data_list(self) -> List[dict]:
        """The info file's frames; a missing file names what to run."""
        if not self._exists(self.ann_file, fileio.isfile):
            partial = osp.dirname(self.ann_file) + '.partial'
            hint = (f'{partial} exists: tools/create_data.py was interrupted, run it again'
                    if self._exists(partial, fileio.isdir)
                    else 'make it with tools/create_data.py')
            raise FileNotFoundError(
                f'info file {self.ann_file} not found; {hint} (a data_root given to '
                "mmdet3d's own tools as --cfg-options data_root=... does not reach the "
                'datasets: give dataset.data_root of each dataloader, or use the '
                "plugin's tools, which expand it)")
        data_list = super().load_data_list()
        if not data_list:
            raise ValueError(f'info file {self.ann_file} has no sample (its data_list is '
                             'empty): make it again with tools/create_data.py, or give '
                             'another ann_file')
        # traversal counts (info_checks.py)
        self.traversal_counts = traversal_counts(data_list)
        log_traversal_counts(self.traversal_counts, self.metainfo, self.ann_file,
                             self.test_mode)
        check_traversal_count(self._pipeline_cfg, self.traversal_counts, self.ann_file)
        return data_list

    def _exists(self, path: str, test) -> bool:
        """``test`` (``fileio.isfile`` / ``isdir``) through the dataset's storage backend
        (``backend_args``); a backend that cannot tell (no such query, e.g. HTTP) counts
        the path as present, so its own read reports the problem."""
        for query in (test, fileio.exists):
            try:
                return bool(query(path, backend_args=self.backend_args))
            except (NotImplementedError, AttributeError):
                continue
        return True

    def prepare_data(self, idx: int) -> Optional[dict]:
        """The pipeline's output for sample ``idx``; when the pipeline fails on an image
        that is missing or cannot be decoded (truncated or corrupt), the error names the
        file and which of the two (:func:`..info_checks.image_error`)."""
        try:
            return super().prepare_data(idx)
        except Exception as e:
            paths = [img.get('img_path') for img in
                     self.get_data_info(int(idx)).get('images', {}).values()]
            problems = image_problems(p for p in paths if p)
            if not problems:
                raise
            raise image_error(problems, idx, self.ann_file, self.metainfo,
                              self.data_prefix, e) from e

    def parse_data_info(self, info: dict) -> Union[dict, List[dict]]:
        """The sample(s) of one frame, with ``past_traversals`` and ``traversal_store``
        (:func:`..frame_samples.frame_samples`, shared with the inferencer). Before the
        first, the file's dataset is compared with the class's (info_checks.py)."""
        if not self._info_checked:
            check_info_dataset(self.INFO_DATASET, self.metainfo, self.ann_file,
                               type(self).__name__)
            self._info_checked = True
        def parse(sample: dict) -> dict:
            sample['instances'] = self._seen(sample['instances'], info)
            return super(PastTraversalDataset, self).parse_data_info(sample)

        samples = frame_samples(info, self.load_type == 'mv_image_based',
                                traversal_store=self._store_dir(), parse=parse)
        return samples[0] if self.load_type == 'frame_based' else samples

    def _seen(self, instances, info):
        """The instances kept as training targets (all in test mode or at 0)."""
        if self.test_mode or self.min_lidar_pts == 0:
            return instances
        if any('num_lidar_pts' not in i for i in instances):
            raise ValueError(f'{self.ann_file}: sample {info.get("token")!r} has instances '
                             'without num_lidar_pts (an info file from before cam_instances '
                             'carried it); make it again with tools/create_data.py, or set '
                             'min_lidar_pts=0')
        keep = enough_lidar_points([i['num_lidar_pts'] for i in instances],
                                   self.min_lidar_pts)
        return [i for i, k in zip(instances, keep) if k]

    def __getitem__(self, idx: int) -> dict:
        """The sample after the pipeline. In training, an index from a
        ``ResumableSampler`` (a ``StreamIndex``) seeds the pipeline's random augmentation
        and the draw that replaces a sample the pipeline drops (``filter_empty_gt``: no
        box), so a resumed run gets the samples of the uninterrupted one
        (:mod:`...utils.sample_rng`). Other indices: mmengine's behaviour."""
        key = stream_key(idx)
        if key is None or self.test_mode:
            return super().__getitem__(idx if key is None else int(idx))
        if not self._fully_initialized:
            self.full_init()
        first = idx = int(idx)
        draw = replacement_rng(key)
        for attempt in range(self.max_refetch + 1):
            with sample_rngs(key, attempt):
                data = self.prepare_data(idx)
            if data is not None:
                return data
            idx = int(draw.integers(len(self)))
        raise RuntimeError(f'{self.ann_file}: no training sample with boxes after '
                           f'{self.max_refetch + 1} draws from sample {first} (the pipeline '
                           'drops samples without boxes, filter_empty_gt=True); check the '
                           'classes and the box filters, or set filter_empty_gt=False')

    def get_data_info(self, idx: int) -> dict:
        """The sample; in ``mv_image_based`` mode ``sample_idx`` is the frame's (mmengine
        would set the per-camera index), so a frame's cameras share it."""
        info = super().get_data_info(idx)
        if 'frame_sample_idx' in info:
            info['sample_idx'] = info['frame_sample_idx']
        return info

    def parse_ann_info(self, info: dict) -> dict:
        """Annotations; camera-frame boxes in ``mv_image_based`` mode. Instances of classes
        outside ``metainfo.classes`` (label -1) are dropped, as mmdet3d's own datasets do."""
        ann = super().parse_ann_info(info)
        if ann is not None:
            ann = self._remove_dontcare(ann)
        if self.load_type == 'frame_based':
            if ann is None:
                ann = dict(gt_bboxes_3d=np.zeros((0, 7), np.float32),
                           gt_labels_3d=np.zeros(0, np.int64))
            ann['gt_bboxes_3d'] = LiDARInstance3DBoxes(ann['gt_bboxes_3d'], box_dim=7)
            return ann
        if ann is None:
            ann = dict(gt_bboxes_3d=np.zeros((0, 7), np.float32),
                       gt_labels_3d=np.zeros(0, np.int64),
                       gt_bboxes=np.zeros((0, 4), np.float32),
                       gt_bboxes_labels=np.zeros(0, np.int64),
                       attr_labels=np.zeros(0, np.int64),
                       centers_2d=np.zeros((0, 2), np.float32), depths=np.zeros(0, np.float32))
        ann['gt_bboxes_3d'] = CameraInstance3DBoxes(ann['gt_bboxes_3d'], box_dim=7)
        return ann


@DATASETS.register_module()
class LyftResplitDataset(PastTraversalDataset):
    """Lyft L5 with the geographic re-split (info files from tools/create_data.py lyft)."""
    METAINFO = dict(classes=('car', 'truck', 'bus', 'bicycle', 'pedestrian'))
    INFO_DATASET = 'lyft'


@DATASETS.register_module()
class Ithaca365Dataset(PastTraversalDataset):
    """Ithaca365 (info files from tools/create_data.py ithaca365)."""
    METAINFO = dict(classes=('car', 'pedestrian'))
    INFO_DATASET = 'ithaca365'
