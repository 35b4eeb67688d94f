"""``AsyncDepthLocalVisualizer``: mmdet3d's ``Det3DLocalVisualizer`` with the past-depth panel.

One picture per sample, side by side (RGB):

1. the camera image with the projected 3D boxes (ground truth green, predictions by
   class palette, a second model's in orange), drawn by ``draw_proj_bboxes_3d``;
2. the past-depth panel: the image dimmed, with the past traversals' depth drawn by
   ``draw_points_on_image`` (the farthest depth per pixel over the real traversals, or
   the past points projected; near red, far blue), captioned with the traversal count;
3. the bird's-eye view (camera frame: x right, z forward up; the ego at the bottom
   centre), drawn by ``set_bev_image`` / ``draw_bev_bboxes``.

It is the visualizer of the plugin's configs (``configs/_base_/default_runtime.py``), so
``tools/test.py CONFIG CKPT --show-dir DIR --task mono_det`` writes one such picture per
sample (the depth maps reach it through
:class:`~.hook.PastDepthVisualizationHook`), and of the inferencer and the drive video.
"""
from typing import List, Optional, Sequence, Tuple, Union

import mmcv
import numpy as np
import torch
from mmdet3d.registry import VISUALIZERS
from mmdet3d.structures import (
    Box3DMode,
    CameraInstance3DBoxes,
    Det3DDataSample,
    LiDARInstance3DBoxes,
)
from mmdet3d.visualization import Det3DLocalVisualizer
from mmengine.visualization import Visualizer

from ..structures.projection import compose_lidar2img

__all__ = ['AsyncDepthLocalVisualizer', 'farthest_past_depth']

GT_COLOR = (60, 220, 60)          # RGB
BASELINE_COLOR = (255, 160, 0)
PRED_COLOR = (40, 120, 255)
BoxLayer = Tuple[CameraInstance3DBoxes, Union[Tuple[int, int, int], List[Tuple[int, ...]]]]


def farthest_past_depth(past_depth: np.ndarray, past_mask: Optional[np.ndarray] = None
                        ) -> np.ndarray:
    """(H, W) farthest depth per pixel over the real traversals of (T, H, W) depth maps
    (-1 where none has a point)."""
    d = np.asarray(past_depth, np.float32)
    if d.ndim == 2:
        d = d[None]
    if past_mask is not None:
        d = d[np.asarray(past_mask, bool).reshape(-1)[:len(d)]]
    if not len(d):
        return np.full(np.asarray(past_depth).shape[-2:], -1.0, np.float32)
    return np.where((d > 0).any(0), np.where(d > 0, d, -1).max(0), -1.0).astype(np.float32)


def _numpy(x) -> np.ndarray:
    return x.detach().cpu().numpy() if isinstance(x, torch.Tensor) else np.asarray(x)


@VISUALIZERS.register_module()
class AsyncDepthLocalVisualizer(Det3DLocalVisualizer):
    """``Det3DLocalVisualizer`` that adds the past-depth panel and the bird's-eye view.

    Args:
        max_depth (float): Top of the depth colour scale (m). Defaults to 60.
        bev_range (float): Metres ahead shown by the bird's-eye view. Defaults to 60.
        min_height (int): Small images are enlarged (nearest) to at least this many rows
            so that lines stay visible. Defaults to 240.
        camera (int): The camera drawn of a multi-view sample. Defaults to 0.
        name (str): The instance name (mmengine's ``ManagerMixin``).
        **kwargs: ``Det3DLocalVisualizer`` arguments (``vis_backends``, ...).
    """

    def __init__(self, name: str = 'visualizer', max_depth: float = 60.0,
                 bev_range: float = 60.0, min_height: int = 240, camera: int = 0,
                 **kwargs) -> None:
        super().__init__(name=name, **kwargs)
        self.max_depth = float(max_depth)
        self.bev_range = float(bev_range)
        self.min_height = int(min_height)
        self.camera = int(camera)

    # ------------------------------------------------------------------ panels
    def _scale(self, img: np.ndarray) -> int:
        return max(1, int(round(self.min_height / max(img.shape[0], 1))))

    def _enlarged(self, img: np.ndarray, scale: int) -> np.ndarray:
        img = np.ascontiguousarray(img[..., :3]).astype(np.uint8)
        return img if scale == 1 else mmcv.imrescale(img, float(scale),
                                                     interpolation='nearest')

    def draw_image_panel(self, img: np.ndarray, cam2img: np.ndarray,
                         layers: Sequence[BoxLayer]) -> np.ndarray:
        """The image (RGB) with camera-frame boxes projected by ``cam2img`` (3x3 / 4x4,
        this image's pixels); ``layers``: (boxes, colour or per-box colours), drawn in
        order."""
        scale = self._scale(img)
        k = np.diag([scale, scale, 1.0, 1.0]) @ _square(cam2img)
        self.set_image(self._enlarged(img, scale))
        for boxes, color in layers:
            boxes = _in_front(boxes)
            if len(boxes):
                colors = color if isinstance(color, list) else [color] * len(boxes)
                self.draw_proj_bboxes_3d(boxes, dict(cam2img=k), edge_colors=colors,
                                         line_widths=1, alpha=0.15)
        return self.get_image()

    def draw_past_depth_panel(self, img: np.ndarray, depth: Optional[np.ndarray] = None,
                              points: Optional[np.ndarray] = None,
                              pts2img: Optional[np.ndarray] = None,
                              caption: str = '') -> np.ndarray:
        """The image dimmed, with past depth drawn by ``draw_points_on_image``: a depth
        map (H, W) of this image (metres, -1 empty), or points (P, 3) with their
        projection ``pts2img`` (4x4) into this image."""
        scale = self._scale(img)
        self.set_image((self._enlarged(img, scale) * 0.45).astype(np.uint8))
        if depth is not None:
            v, u = np.nonzero(np.asarray(depth) > 0)
            d = np.asarray(depth)[v, u].astype(np.float64)
            # pixels as points whose projection is themselves: (u d, v d, d) -> (u, v, d)
            points = np.stack([(u + 0.5) * d, (v + 0.5) * d, d], 1)
            pts2img = np.eye(4)
        if points is not None and len(points):
            m = np.diag([scale, scale, 1.0, 1.0]) @ _square(pts2img)
            q = np.c_[np.asarray(points, np.float64)[:, :3], np.ones(len(points))] @ m.T
            h, w = self.height, self.width
            with np.errstate(divide='ignore', invalid='ignore'):
                uv = q[:, :2] / q[:, 2:3]
            keep = (q[:, 2] > 0.1) & (uv[:, 0] >= 0) & (uv[:, 0] < w) & \
                (uv[:, 1] >= 0) & (uv[:, 1] < h)
            if keep.any():
                pts = np.asarray(points, np.float64)[keep, :3]
                # the colour map wraps at max_depth: clip below it
                z = np.minimum(q[keep, 2], self.max_depth * 0.999)
                pts = pts * (z / q[keep, 2])[:, None]
                self.draw_points_on_image(pts, m,
                                          sizes=max(1, scale * scale),
                                          max_depth=self.max_depth)
                # colours on the absolute scale 0..max_depth (matplotlib would stretch
                # the colour map over the drawn points' own range)
                self.ax_save.collections[-1].set_clim(0.0, 1.0)
        if caption:
            self.draw_texts(caption, np.array([3, 3]), font_sizes=9, colors='white',
                            vertical_alignments='top')
        return self.get_image()

    def draw_bev_panel(self, size: int, layers: Sequence[BoxLayer],
                       points: Optional[np.ndarray] = None) -> np.ndarray:
        """(size, size) bird's-eye view of camera-frame boxes (x right, z forward up,
        ego at the bottom centre) and optional camera-frame points (P, 3)."""
        canvas = np.zeros((size, size, 3), np.uint8)
        self.set_image(canvas)          # sizes the figure; set_bev_image keeps its size
        self.set_bev_image(canvas)
        scale = size / self.bev_range
        if points is not None and len(points):
            p = np.asarray(points, np.float64)
            xy = np.stack([p[:, 0] * scale + size / 2, p[:, 2] * scale], 1)
            ok = (xy >= 0).all(1) & (xy < size).all(1)
            if ok.any():
                self.draw_points(xy[ok], colors='grey', sizes=np.full(ok.sum(), 1))
        for boxes, color in layers:
            if len(boxes):
                colors = color if isinstance(color, list) else [color] * len(boxes)
                self.draw_bev_bboxes(boxes, scale=scale, edge_colors=colors)
        # the canvas is the BEV image itself (the guide lines would widen the limits)
        self.ax_save.set_xlim(0, size)
        self.ax_save.set_ylim(0, size)
        return self.get_image()

    def draw_panels(self, img: np.ndarray, cam2img: np.ndarray, layers: Sequence[BoxLayer],
                    past_depth: Optional[np.ndarray] = None,
                    past_points: Optional[np.ndarray] = None,
                    lidar2cam: Optional[np.ndarray] = None, caption: str = '',
                    depth_caption: str = '') -> np.ndarray:
        """Image with boxes | past depth | bird's-eye view, one RGB picture.

        Args:
            img (np.ndarray): (H, W, 3) RGB image whose pixels ``cam2img`` maps to.
            cam2img (np.ndarray): Its intrinsics (3x3 / 4x4).
            layers: (camera-frame boxes, colour) drawn in the image and the BEV.
            past_depth (np.ndarray, optional): (H, W) past depth of this image.
            past_points (np.ndarray, optional): (P, 3) past points in the LiDAR frame
                (with ``lidar2cam``), drawn when no ``past_depth`` is given and in the BEV.
            caption (str): Text at the top left of the picture.
        """
        left = self.draw_image_panel(img, cam2img, layers)
        cam_points = None
        if past_points is not None and lidar2cam is not None and len(past_points):
            p = np.c_[np.asarray(past_points, np.float64)[:, :3], np.ones(len(past_points))]
            cam_points = (p @ _square(lidar2cam).T)[:, :3]
        middle = self.draw_past_depth_panel(
            img, depth=past_depth, points=None if past_depth is not None else cam_points,
            pts2img=_square(cam2img), caption=depth_caption)
        right = self.draw_bev_panel(left.shape[0], layers, cam_points)
        self.set_image(np.concatenate([left, middle, right], 1))
        if caption:
            self.draw_texts(caption, np.array([3, left.shape[0] - 3]), font_sizes=9,
                            colors='white', vertical_alignments='bottom')
        return self.get_image()

    # ------------------------------------------------------------------ samples
    def sample_panels(self, img: np.ndarray, data_sample: Det3DDataSample,
                      draw_gt: bool = True, draw_pred: bool = True,
                      pred_score_thr: float = 0.3, past_depth=None, past_mask=None,
                      caption: str = '') -> np.ndarray:
        """The picture of one model sample (its ``metainfo``: ``cam2img``, for multi-view
        samples ``lidar2cam`` / ``img_aug_matrix`` per camera); ``img`` is the raw image
        (resized to the network input) or the list of a multi-view sample's images.
        ``past_depth`` / ``past_mask`` default to the sample's own fields of these names
        (set by :class:`~.hook.PastDepthVisualizationHook` and the inferencer)."""
        meta = data_sample.metainfo
        if past_depth is None and 'past_depth' in data_sample:
            past_depth, past_mask = data_sample.past_depth, data_sample.get('past_mask')
        multi = isinstance(img, (list, tuple)) or (np.ndim(img) == 4)
        cam = self.camera if multi else None
        if multi:
            img = img[cam]
            cam2img = compose_lidar2img(meta['cam2img'][cam], np.eye(4),
                                        _pick(meta.get('img_aug_matrix'), cam))
            lidar2cam = _square(meta['lidar2cam'][cam])
            lidar_aug = meta.get('lidar_aug_matrix')
            if lidar_aug is not None:
                lidar2cam = lidar2cam @ np.linalg.inv(_square(lidar_aug))
        else:
            cam2img, lidar2cam = _square(meta['cam2img']), None
        shape = meta.get('img_shape')
        img = _numpy(img)
        if img.ndim == 3 and img.shape[0] == 3 and img.shape[-1] != 3:
            img = img.transpose(1, 2, 0)[..., ::-1]          # packed (3, H, W) BGR
        if shape is not None and tuple(img.shape[:2]) != tuple(shape[:2]):
            img = mmcv.imresize(img, (int(shape[1]), int(shape[0])))
        layers = []
        for key, color in (('gt_instances_3d', GT_COLOR), ('pred_instances_3d', None)):
            if key not in data_sample or not (draw_gt if color else draw_pred):
                continue
            inst = data_sample.get(key)
            if color is None and 'scores_3d' in inst:
                inst = inst[inst.scores_3d > pred_score_thr]
            boxes = self._to_camera(inst.bboxes_3d, lidar2cam)
            if color is None:
                palette = self.dataset_meta.get('palette') if self.dataset_meta else None
                labels = _numpy(inst.labels_3d).astype(int).tolist() if len(inst) else []
                color = [tuple(palette[i]) for i in labels] if palette else PRED_COLOR
            layers.append((boxes, color))
        depth = None
        n_trav = None
        if past_depth is not None:
            d = _numpy(past_depth)
            m = None if past_mask is None else _numpy(past_mask)
            if multi:
                d = d[cam]
                m = None if m is None else m[cam]
            depth = farthest_past_depth(d[..., :img.shape[0], :img.shape[1]], m)
            n_trav = int(np.asarray(m, bool).sum()) if m is not None else len(d)
        depth_caption = ('no past depth given' if depth is None else
                         f'{n_trav} past traversal{"s" if n_trav != 1 else ""}')
        return self.draw_panels(img, cam2img, layers, past_depth=depth,
                                caption=caption, depth_caption=depth_caption)

    @staticmethod
    def _to_camera(boxes, lidar2cam) -> CameraInstance3DBoxes:
        if isinstance(boxes, CameraInstance3DBoxes):
            return CameraInstance3DBoxes(boxes.tensor[:, :7].detach().cpu().float())
        if lidar2cam is None:
            raise ValueError('LiDAR-frame boxes need the lidar2cam of the drawn camera')
        lid = LiDARInstance3DBoxes(boxes.tensor[:, :7].detach().cpu().float())
        return lid.convert_to(Box3DMode.CAM, rt_mat=torch.as_tensor(
            np.asarray(lidar2cam), dtype=torch.float32))

    def add_datasample(self, name: str, data_input: dict,
                       data_sample: Optional[Det3DDataSample] = None,
                       draw_gt: bool = True, draw_pred: bool = True, show: bool = False,
                       wait_time: float = 0, out_file: Optional[str] = None,
                       o3d_save_path: Optional[str] = None, vis_task: str = 'mono_det',
                       pred_score_thr: float = 0.3, step: int = 0,
                       show_pcd_rgb: bool = False, past_depth=None, past_mask=None,
                       caption: str = '') -> Optional[np.ndarray]:
        """As ``Det3DLocalVisualizer.add_datasample``; for camera tasks (``mono_det``,
        ``multi-view_det``) the picture of :meth:`sample_panels`, written to
        ``out_file`` (always one picture per sample, boxes or none), shown, or added to
        the backends. Returns that picture (RGB). Other tasks: the stock behaviour."""
        if vis_task not in ('mono_det', 'multi-view_det') or data_sample is None or \
                'img' not in data_input:
            return super().add_datasample(
                name, data_input, data_sample, draw_gt=draw_gt, draw_pred=draw_pred,
                show=show, wait_time=wait_time, out_file=out_file,
                o3d_save_path=o3d_save_path, vis_task=vis_task,
                pred_score_thr=pred_score_thr, step=step, show_pcd_rgb=show_pcd_rgb)
        drawn = self.sample_panels(data_input['img'], data_sample, draw_gt, draw_pred,
                                   pred_score_thr, past_depth, past_mask, caption)
        if show:
            Visualizer.show(self, drawn, win_name=name, wait_time=wait_time)
        if out_file is not None:
            if not out_file.endswith(('.png', '.jpg')):
                out_file = f'{out_file}.png'
            mmcv.imwrite(drawn[..., ::-1], out_file)
        elif not show:
            self.add_image(name, drawn, step)
        return drawn


def _square(m) -> np.ndarray:
    m = _numpy(m).astype(np.float64)
    out = np.eye(4)
    out[:m.shape[0], :m.shape[1]] = m
    return out


def _pick(values, i):
    return None if values is None else values[i]


def _in_front(boxes: CameraInstance3DBoxes) -> CameraInstance3DBoxes:
    """The boxes whose corners are all in front of the camera (z > 0.5 m): a projection
    of a box behind the camera is meaningless."""
    if not len(boxes):
        return boxes
    keep = (boxes.corners[..., 2] > 0.5).all(1)
    return boxes[keep]
