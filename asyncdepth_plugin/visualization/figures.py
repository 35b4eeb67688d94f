"""The paper's pictures, as PNG files.

- Figure 1 (:func:`draw_depth_overlay`): the camera image, and the image with each past
  traversal's depth map overlaid (valid pixels coloured by depth).
- Figure S1 (:func:`draw_detections`): ground truth and predictions of several models,
  in the image (projected 3D boxes) and in bird's-eye view (camera frame: x right,
  z forward), side by side.

Frames: boxes are ``CameraInstance3DBoxes`` of the drawn camera (mmdet3d: x right, y down,
z forward, bottom centre); pixels are those of the final network input. The panels (boxes
in the image and in bird's-eye view, depth points) are drawn by the plugin's visualizer
(:class:`~.visualizer.AsyncDepthLocalVisualizer`); this module lays them out as figures.
"""
import copy
import os.path as osp
from typing import Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import torch
from mmdet3d.registry import DATASETS
from mmdet3d.structures import CameraInstance3DBoxes
from mmengine.config import Config
from mmengine.dataset import BaseDataset, pseudo_collate

from ..utils import atomic_write
from .visualizer import AsyncDepthLocalVisualizer

__all__ = ['draw_depth_overlay', 'draw_detections', 'draw_sample_figures', 'prepare_sample',
           'build_test_dataset']

_COLORS = [(255, 127, 14), (31, 119, 180), (148, 103, 189), (214, 39, 40)]   # RGB, tab:
_GT = (50, 205, 50)
_VIS = 'asyncdepth_figures'


def _visualizer(max_depth: float = 60.0, bev_range: float = 60.0
                ) -> AsyncDepthLocalVisualizer:
    if AsyncDepthLocalVisualizer.check_instance_created(_VIS):
        vis = AsyncDepthLocalVisualizer.get_instance(_VIS)
    else:
        vis = AsyncDepthLocalVisualizer.get_instance(_VIS, min_height=1)
    vis.max_depth, vis.bev_range = float(max_depth), float(bev_range)
    return vis


def _plt():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def _save(fig, path):
    plt = _plt()
    atomic_write(path, lambda f: fig.savefig(f, format='png', dpi=110, bbox_inches='tight'))
    plt.close(fig)
    return path


def draw_depth_overlay(img: np.ndarray, depth: np.ndarray, mask: np.ndarray, path: str,
                       max_depth: float = 60.0, title: str = '') -> str:
    """Figure 1: the image, then the image with each real traversal's depth overlaid.

    Args:
        img: (H, W, 3) uint8 RGB.
        depth: (T, H', W') metres, -1 empty (H' >= H, W' >= W: padding is cut off).
        mask: (T,) bool, real traversals.
        path: PNG to write.
        max_depth: Top of the colour scale in metres.
        title: Figure title.

    Returns:
        str: ``path``.
    """
    plt = _plt()
    h, w = img.shape[:2]
    real = [t for t in range(len(depth)) if mask[t]]
    n = 1 + max(len(real), 1)
    cols = min(n, 3)
    rows = -(-n // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols * w / max(h, 1) * 0.8 + 0.5,
                                                  2.9 * rows), squeeze=False)
    for ax in axes.ravel():
        ax.axis('off')
    axes[0, 0].imshow(img)
    axes[0, 0].set_title('camera image', fontsize=9)
    vis = _visualizer(max_depth)
    for k, t in enumerate(real or [None]):
        ax = axes.ravel()[k + 1]
        if t is None:
            ax.imshow((img * 0.45).astype(np.uint8))
            ax.set_title('no past traversal', fontsize=9)
            continue
        d = depth[t, :h, :w]
        ax.imshow(vis.draw_past_depth_panel(img, depth=d))
        ax.set_title(f'traversal {t + 1}: {int((d > 0).sum())} px', fontsize=9)
    if real:
        sm = plt.cm.ScalarMappable(cmap='jet', norm=plt.Normalize(0, max_depth))
        fig.colorbar(sm, ax=axes.ravel().tolist(), shrink=0.7, label='depth (m)')
    if title:
        fig.suptitle(title, fontsize=10)
    return _save(fig, path)


def _as_boxes(boxes) -> CameraInstance3DBoxes:
    if isinstance(boxes, CameraInstance3DBoxes):
        return boxes
    return CameraInstance3DBoxes(torch.as_tensor(np.asarray(boxes, np.float32).reshape(-1, 7)))


def draw_detections(img: np.ndarray, cam2img: np.ndarray,
                    gt_boxes: Union[CameraInstance3DBoxes, np.ndarray],
                    preds: Dict[str, Tuple[object, np.ndarray]], path: str,
                    score_thr: float = 0.3, bev_extent: Tuple[float, float] = (30.0, 60.0),
                    title: str = '') -> str:
    """Figure S1: ground truth (green) and each model's predictions, image and BEV.

    Args:
        img: (H, W, 3) uint8 RGB.
        cam2img: (3, 3) or (4, 4) intrinsics of ``img``.
        gt_boxes: CameraInstance3DBoxes or (N, 7) camera-frame boxes.
        preds: model name -> (boxes, scores (M,)); drawn where score >= ``score_thr``.
        path: PNG to write.
        score_thr: Score threshold of the drawn predictions.
        bev_extent: (half width, depth) of the BEV panels in metres.
        title: Figure title.

    Returns:
        str: ``path``.
    """
    plt = _plt()
    gt = _as_boxes(gt_boxes)
    h, w = img.shape[:2]
    n = max(len(preds), 1)
    fig, axes = plt.subplots(2, n, figsize=(4.2 * n, 7.6), squeeze=False,
                             gridspec_kw=dict(height_ratios=[h / w * 4.2, 4.2]))
    vis = _visualizer(bev_range=bev_extent[1])
    half = bev_extent[1] / 2
    for col, (name, (boxes, scores)) in enumerate(preds.items()):
        keep = np.asarray(scores) >= score_thr
        pb = _as_boxes(boxes)[torch.as_tensor(keep)]
        color = _COLORS[col % len(_COLORS)]
        layers = [(gt, _GT), (pb, color)]
        ax = axes[0, col]
        ax.imshow(vis.draw_image_panel(img, cam2img, layers))
        ax.axis('off')
        ax.set_title(f'{name}: {int(keep.sum())} boxes (score >= {score_thr:g})', fontsize=9)
        ax = axes[1, col]
        # the visualizer's BEV: x right, z forward up, the ego at the bottom centre
        ax.imshow(vis.draw_bev_panel(400, layers), extent=(-half, half, 0, bev_extent[1]))
        ax.plot([], [], color=np.array(_GT) / 255, label='ground truth')
        ax.plot([], [], color=np.array(color) / 255, label=name)
        for r in (30, 50):
            ax.add_patch(plt.Circle((0, 0), r, fill=False, ls=':', color='grey', lw=0.7))
        ax.set(xlim=(-bev_extent[0], bev_extent[0]), ylim=(0, bev_extent[1]),
               xlabel='x (m, right)', ylabel='z (m, forward)', aspect='equal')
        ax.legend(loc='upper right', fontsize=7)
    if title:
        fig.suptitle(title, fontsize=10)
    return _save(fig, path)


def build_test_dataset(cfg: Config) -> BaseDataset:
    """The config's test dataset (shorthands expanded by the caller)."""
    return DATASETS.build(copy.deepcopy(cfg.test_dataloader.dataset))


def prepare_sample(cfg: Config, index: int, dataset: Optional[BaseDataset] = None) -> dict:
    """One sample of the config's test dataset through its pipeline, ready to draw.

    Args:
        cfg: The config (shorthands expanded).
        index: Sample index in the test dataset.
        dataset: That dataset, when already built (:func:`build_test_dataset`).

    Returns:
        dict: ``batch`` (a one-sample batch for ``model.test_step``), ``img`` (H, W, 3)
        uint8 RGB, ``cam2img`` (4, 4), ``gt`` (CameraInstance3DBoxes of this camera),
        ``past_depth`` (T, H, W) / ``past_mask`` (T,) when the pipeline renders them,
        ``sample_idx``, ``img_path``.
    """
    dataset = build_test_dataset(cfg) if dataset is None else dataset
    if not 0 <= index < len(dataset):
        raise IndexError(f'sample {index} of a test set of {len(dataset)}')
    item = dataset[index]
    info = dataset.get_data_info(index)
    ds = item['data_samples']
    img = item['inputs']['img'].numpy().transpose(1, 2, 0)[..., ::-1].copy()   # BGR -> RGB
    ann = info.get('eval_ann_info') or {}
    gt = ann.get('gt_bboxes_3d')
    gt = gt if gt is not None else CameraInstance3DBoxes(torch.zeros(0, 7))
    out = dict(batch=pseudo_collate([item]), img=img.astype(np.uint8),
               cam2img=np.asarray(ds.metainfo['cam2img'], np.float64), gt=gt,
               sample_idx=ds.metainfo.get('sample_idx'), img_path=ds.metainfo.get('img_path'))
    if 'past_depth' in item['inputs']:
        out['past_depth'] = item['inputs']['past_depth'].numpy()
        out['past_mask'] = item['inputs']['past_mask'].numpy()
    return out


def _pick_samples(dataset, num: int) -> List[int]:
    """Test samples with the most ground truth at 30-50 m, spread over the set."""
    n = len(dataset)
    scored = []
    for i in np.linspace(0, n - 1, min(n, 60)).astype(int):
        gt = (dataset.get_data_info(int(i)).get('eval_ann_info') or {}).get('gt_bboxes_3d')
        if gt is None or len(gt) == 0:
            continue
        z = gt.tensor[:, 2].numpy()
        scored.append((int(((z >= 30) & (z < 50)).sum()) * 10 + len(z), int(i)))
    scored.sort(reverse=True)
    return sorted(i for _, i in scored[:num]) or [0]


def draw_sample_figures(cfg: Config, models: Dict[str, Tuple[Config, torch.nn.Module]],
                        out_dir: str, indices: Optional[Sequence[int]] = None, num: int = 3,
                        score_thr: float = 0.3) -> List[str]:
    """Figure 1 for test samples of an AsyncDepth config and, with models, Figure S1.

    Args:
        cfg: An AsyncDepth config (shorthands expanded) whose test pipeline renders past_depth.
        models: name -> (its config, loaded model); each sample goes through its own
            model's config. Empty: Figure 1 only.
        out_dir: Where ``sample<i>_fig1_depth.png`` / ``sample<i>_figS1_detections.png``
            go.
        indices: Test sample indices; default ``num`` samples with far ground truth.
        num: How many samples to pick without ``indices``.
        score_thr: Score threshold of the drawn predictions.

    Returns:
        list[str]: The written PNGs.
    """
    datasets = {}

    def dataset_of(c):
        if id(c) not in datasets:
            datasets[id(c)] = build_test_dataset(c)
        return datasets[id(c)]

    files = []
    for i in (indices if indices is not None else _pick_samples(dataset_of(cfg), num)):
        s = prepare_sample(cfg, int(i), dataset_of(cfg))
        if 'past_depth' not in s:
            raise ValueError('the config\'s test pipeline renders no past_depth: Figure 1 '
                             'needs an AsyncDepth config')
        name = f'sample{int(i):05d}'
        what = f'sample {s["sample_idx"]}, {osp.basename(str(s["img_path"]))}'
        files.append(draw_depth_overlay(s['img'], s['past_depth'], s['past_mask'],
                                        osp.join(out_dir, f'{name}_fig1_depth.png'),
                                        title=f'Past-traversal depth maps ({what})'))
        if not models:
            continue
        preds = {}
        for label, (c, model) in models.items():
            batch = s['batch'] if c is cfg else prepare_sample(c, int(i), dataset_of(c))['batch']
            with torch.no_grad():
                res = model.test_step(batch)[0].pred_instances_3d
            preds[label] = (res.bboxes_3d.tensor.cpu()[:, :7].numpy(),
                            res.scores_3d.cpu().numpy())
        files.append(draw_detections(s['img'], s['cam2img'], s['gt'], preds,
                                     osp.join(out_dir, f'{name}_figS1_detections.png'),
                                     score_thr=score_thr, title=f'Detections ({what})'))
    return files
