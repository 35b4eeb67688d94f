"""A dataset of generated monocular 3D scenes, for smoke runs without any data on disk.

Every sample is a single camera image (H x W x 3, uint8, BGR) with boxes standing on a
flat ground plane in the camera frame (x right, y down, z forward). Each box is painted
as a filled rectangle over its projected 2D extent, so a detector can learn something in a
few iterations. The same index always gives the same sample (seeded per index).

The results dict handed to the pipeline holds what ``LoadImageFromFileMono3D`` and
``LoadAnnotations3D`` would have produced, so the stock transforms that follow them
(``RandomFlip3D``, ``Resize3D``, ``Pack3DDetInputs``, ...) run unchanged.

Frames: the LiDAR frame is the ego frame here (x forward, y left, z up, origin on the
ground); the camera looks along ego x from 1.6 m above the ground. With ``info_file`` the
dataset also writes its ground truth as an mmdet3d v2 info file, LiDAR-frame boxes, so
that ``AsyncDepthDetMetric`` can evaluate predictions on it.
"""
from typing import List, Optional, Sequence, Tuple

import numpy as np
import torch
from mmdet3d.registry import DATASETS
from mmdet3d.structures import Box3DMode, CameraInstance3DBoxes
from mmengine.dataset import BaseDataset

from ..structures import camera_boxes_to_lidar, image_extent, project_to_image
from ..utils import dump_atomic

__all__ = ['RandomMono3DDataset']

# Mean (l, h, w) in metres per class, in the order of ``classes``; other classes get cars.
_MEAN_LHW = {'car': (4.5, 1.6, 1.9), 'truck': (8.0, 3.2, 2.6), 'bus': (11.0, 3.3, 2.9),
             'bicycle': (1.8, 1.3, 0.6), 'pedestrian': (0.8, 1.75, 0.7)}


@DATASETS.register_module()
class RandomMono3DDataset(BaseDataset):
    """Generated single-camera scenes with 3D boxes.

    Args:
        num_samples (int): Number of samples. Defaults to 16.
        img_shape (tuple[int, int]): (H, W) of the images. Defaults to (128, 224).
        classes (tuple[str]): Class names. Defaults to ('car', 'pedestrian').
        max_boxes (int): Largest number of boxes per image. Defaults to 4.
        box_code_size (int): 7, or 9 to append a zero velocity as nuScenes heads expect.
            Defaults to 9.
        seed (int): Base seed; sample ``i`` uses ``seed + i``. Defaults to 0.
        info_file (str, optional): If given, the ground truth of all samples is written
            there (atomically) at construction. Defaults to None.
        pipeline (list[dict]): Transforms after loading. Defaults to [].
        test_mode (bool): Passed to ``BaseDataset``. Defaults to False.
    """

    def __init__(self, num_samples: int = 16, img_shape: Tuple[int, int] = (128, 224),
                 classes: Sequence[str] = ('car', 'pedestrian'), max_boxes: int = 4,
                 box_code_size: int = 9, seed: int = 0, info_file: Optional[str] = None,
                 pipeline: Sequence[dict] = (),
                 test_mode: bool = False) -> None:
        if num_samples < 1:
            raise ValueError(f'num_samples must be >= 1, got {num_samples}')
        if box_code_size not in (7, 9):
            raise ValueError(f'box_code_size must be 7 or 9, got {box_code_size}')
        self.num_samples = int(num_samples)
        self.img_hw = tuple(int(v) for v in img_shape)
        self.max_boxes = int(max_boxes)
        self.box_code_size = box_code_size
        self.seed = int(seed)
        super().__init__(metainfo=dict(classes=tuple(classes)), pipeline=list(pipeline),
                         test_mode=test_mode, serialize_data=False)
        if info_file is not None:
            self.dump_infos(info_file)

    def load_data_list(self) -> List[dict]:
        return [dict(sample_idx=i) for i in range(self.num_samples)]

    def _cam2img(self):
        h, w = self.img_hw
        f = 0.9 * w
        return np.array([[f, 0, w / 2, 0], [0, f, h / 2, 0], [0, 0, 1, 0], [0, 0, 0, 1]],
                        dtype=np.float64)

    @staticmethod
    def _cam2lidar():
        """(4, 4): camera axes to ego axes, camera 1.6 m above the ground."""
        m = np.eye(4)
        m[:3, :3] = [[0, 0, 1], [-1, 0, 0], [0, -1, 0]]
        m[2, 3] = 1.6
        return m

    def dump_infos(self, path: str) -> None:
        """Write every sample's ground truth as an info file (temp file + rename)."""
        cam2lidar = self._cam2lidar()
        lidar2cam = np.linalg.inv(cam2lidar)
        h, w = self.img_hw
        data_list = []
        for idx in range(self.num_samples):
            info = self.get_data_info(idx)
            boxes = info['gt_bboxes_3d']
            lidar = camera_boxes_to_lidar(boxes, cam2lidar)
            instances = [dict(bbox_3d=b[:7].tolist(), bbox_label_3d=int(lab), num_lidar_pts=1)
                         for b, lab in zip(lidar.tensor.numpy(), info['gt_labels_3d'])]
            data_list.append(dict(
                sample_idx=idx, lidar_points=dict(lidar2ego=np.eye(4).tolist()),
                images=dict(CAM_FRONT=dict(cam2img=info['cam2img'],
                                           lidar2cam=lidar2cam.tolist(), height=h, width=w)),
                instances=instances))
        content = dict(metainfo=dict(classes=list(self.metainfo['classes'])),
                       data_list=data_list)
        dump_atomic(content, path, file_format='pkl')

    def get_data_info(self, idx: int) -> dict:
        """Generate sample ``idx``: the image and its annotations.

        Returns:
            dict: ``img`` (H, W, 3) uint8, ``img_shape``, ``ori_shape``, ``cam2img`` (4, 4),
            ``lidar2cam`` (4, 4), ``gt_bboxes_3d`` (CameraInstance3DBoxes), ``gt_labels_3d`` (K,),
            ``gt_bboxes`` (K, 4) xyxy pixels, ``gt_bboxes_labels`` (K,), ``centers_2d``
            (K, 2), ``depths`` (K,), ``attr_labels`` (K,), ``box_type_3d``,
            ``box_mode_3d``, ``sample_idx``.
        """
        rng = np.random.default_rng(self.seed + idx)
        h, w = self.img_hw
        cam2img = self._cam2img()
        img = rng.integers(40, 90, size=(h, w, 3), dtype=np.uint8)
        classes = self.metainfo['classes']
        boxes, labels, rects, centers, depths = [], [], [], [], []
        for _ in range(rng.integers(1, self.max_boxes + 1)):
            label = int(rng.integers(len(classes)))
            lhw = np.array(_MEAN_LHW.get(classes[label], _MEAN_LHW['car']))
            lhw = lhw * rng.uniform(0.9, 1.1, size=3)
            depth = rng.uniform(6.0, 30.0)
            x = rng.uniform(-0.3, 0.3) * depth
            # Camera 1.6 m above a flat ground: the box's bottom centre is at y = 1.6.
            box = CameraInstance3DBoxes(
                torch.tensor([[x, 1.6, depth, *lhw, rng.uniform(-np.pi, np.pi)]],
                             dtype=torch.float32))
            x0, y0, x1, y1 = image_extent(box.corners[0].numpy(), cam2img, (h, w))
            uv, z = project_to_image(box.gravity_center.numpy(), cam2img)
            center = uv[0]
            if x1 - x0 < 2 or y1 - y0 < 2 or not (0 <= center[0] < w and 0 <= center[1] < h):
                continue
            colour = np.array([60 + 190 * (label + 1) / len(classes), 200, 255 - 40 * label])
            img[int(y0):int(y1) + 1, int(x0):int(x1) + 1] = np.clip(colour, 0, 255)
            boxes.append(box.tensor[0].numpy())
            labels.append(label)
            rects.append([x0, y0, x1, y1])
            centers.append(center)
            depths.append(z[0])
        k = len(boxes)
        box_arr = np.zeros((k, self.box_code_size), dtype=np.float32)
        if k:
            box_arr[:, :7] = np.stack(boxes)
        return dict(
            sample_idx=idx,
            img=img,
            img_shape=(h, w),
            ori_shape=(h, w),
            cam2img=cam2img.tolist(),
            lidar2cam=np.linalg.inv(self._cam2lidar()).tolist(),
            gt_bboxes_3d=CameraInstance3DBoxes(box_arr, box_dim=self.box_code_size),
            gt_labels_3d=np.array(labels, dtype=np.int64),
            gt_bboxes=np.array(rects, dtype=np.float32).reshape(k, 4),
            gt_bboxes_labels=np.array(labels, dtype=np.int64),
            centers_2d=np.array(centers, dtype=np.float32).reshape(k, 2),
            depths=np.array(depths, dtype=np.float32),
            attr_labels=np.zeros(k, dtype=np.int64),
            box_type_3d=CameraInstance3DBoxes,
            box_mode_3d=Box3DMode.CAM,
        )
