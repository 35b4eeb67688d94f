"""One frame of an info file (all its cameras) -> the samples the pipeline takes.

The one place for the frame-to-sample step: :class:`~.past_traversal_dataset.PastTraversalDataset`
(``parse_data_info``) and the inferencer (:mod:`asyncdepth_plugin.apis.inferencer`) both call
:func:`frame_samples`, so a frame the inferencer is given yields the samples the dataset
yields for the same info entry.

- ``mono=False`` (``load_type='frame_based'``): one sample, every camera, the frame's
  ``instances``;
- ``mono=True`` (``load_type='mv_image_based'``): one sample per camera, ``images`` holding
  that camera only, ``instances`` its ``cam_instances``, ``cam_name`` naming it,
  ``frame_sample_idx`` the frame's ``sample_idx``, and the camera's ``lidar2cam``,
  ``cam2img`` and ``ori_cam2img`` (a float64 copy: image transforms edit ``cam2img`` in
  place, the renderer needs the dataset's intrinsics plus the recorded augmentation).

Every sample carries ``past_traversals`` (``[]`` when the frame has none),
``lidar2global = ego2global @ lidar2ego`` and, when given, ``traversal_store``.
"""
import copy
from typing import Callable, List, Optional

import numpy as np

__all__ = ['frame_samples', 'MONO_LOADERS', 'is_mono_pipeline']

# image loaders that read exactly one camera per sample
MONO_LOADERS = ('LoadImageFromFileMono3D', 'mmdet3d.LoadImageFromFileMono3D')


def is_mono_pipeline(pipeline) -> bool:
    """Whether a pipeline (a list of transform configs) loads one camera per sample."""
    return any(isinstance(t, dict) and t.get('type') in MONO_LOADERS for t in pipeline or [])


def _identity(sample: dict) -> dict:
    return sample


def frame_samples(info: dict, mono: bool, traversal_store: Optional[str] = None,
                  parse: Callable[[dict], dict] = _identity) -> List[dict]:
    """The pipeline inputs of one info-file frame.

    Args:
        info (dict): The frame (an entry of the info file's ``data_list``): ``images``
            (per camera ``img_path``, ``cam2img``, ``lidar2cam``), ``ego2global``,
            ``lidar_points.lidar2ego``, ``sample_idx`` and what else the file holds.
            Edited in place (the keys above added), as mmdet3d's ``parse_data_info`` does.
        mono (bool): One sample per camera (monocular detectors) or one per frame.
        traversal_store (str, optional): The traversal store's folder, for
            ``LoadPastTraversals``.
        parse (callable): Applied to each sample before the camera's matrices are set:
            the dataset's own step (path prefixes, annotations; ``Det3DDataset``'s
            ``parse_data_info``). Defaults to none.

    Returns:
        list[dict]: One sample (``mono=False``) or one per camera, in the order of
        ``info['images']``.
    """
    for key in ('images', 'ego2global', 'lidar_points'):
        if key not in info:
            raise KeyError(f'frame {info.get("token", info.get("sample_idx"))!r} lacks {key!r}')
    if traversal_store is not None:
        info['traversal_store'] = traversal_store
    info.setdefault('past_traversals', [])
    info['lidar2global'] = (np.asarray(info['ego2global'], np.float64) @
                            np.asarray(info['lidar_points']['lidar2ego'],
                                       np.float64)).tolist()
    if not mono:
        info['instances'] = list(info.get('instances', []))
        return [parse(info)]
    out = []
    for cam, img in dict(info['images']).items():
        cam_info = copy.copy(info)
        cam_info['images'] = {cam: copy.copy(img)}
        cam_info['instances'] = list(info.get('cam_instances', {}).get(cam, []))
        cam_info['cam_name'] = cam
        cam_info['frame_sample_idx'] = info.get('sample_idx')
        sample = parse(cam_info)
        sample['lidar2cam'] = np.asarray(img['lidar2cam'])
        sample['cam2img'] = np.asarray(img['cam2img'])
        sample['ori_cam2img'] = np.array(img['cam2img'], dtype=np.float64)
        out.append(sample)
    return out
