"""The frame-to-sample step is one function: for the same info-file frame, the dataset
(``PastTraversalDataset.parse_data_info``) and the inferencer give equal samples, except
what only the dataset can know (annotations, the LiDAR file, the offline traversal index
and its store)."""
import copy
import os.path as osp

import mmengine
import numpy as np
import pytest
from mmdet3d.registry import DATASETS
from mmengine import fileio
from mmengine.fileio.backends import BaseStorageBackend
from mmengine.registry import init_default_scope

from asyncdepth_plugin.apis import AsyncDepthInferencer, frame_input
from asyncdepth_plugin.datasets.frame_samples import frame_samples
from asyncdepth_plugin.engine import load_config
from tests.conftest import REPO, random_checkpoint

CONFIGS = {
    'mono': 'fcos3d/fcos3d_r18-scratch_fpn_head-gn_1xb4-3000it_synthtown-lyft-mono3d.py',
    'frame': 'lss/lss_r18-scratch_resnet-bev_centerhead_1xb2-3000it_synthtown-lyft.py',
}
# what the dataset's samples hold and an inferencer's input cannot: annotations, the
# LiDAR file, the offline index (the inferencer asks the map instead) and per-sample index
DATASET_ONLY = {'instances', 'cam_instances', 'eval_ann_info', 'ann_info', 'lidar_path',
                'num_pts_feats', 'past_traversals', 'traversal_store', 'sample_idx',
                'lidar_points', 'frame_sample_idx', 'accurate_localization'}


def _equal(a, b, where):
    if isinstance(a, dict):
        assert isinstance(b, dict) and set(a) == set(b), where
        for k in a:
            _equal(a[k], b[k], f'{where}.{k}')
    elif isinstance(a, (np.ndarray, list, tuple)) and not (
            isinstance(a, (list, tuple)) and a and isinstance(a[0], (dict, str))):
        np.testing.assert_array_equal(np.asarray(a, np.float64), np.asarray(b, np.float64),
                                      err_msg=where)
    else:
        assert a == b, where


@pytest.mark.parametrize('kind', list(CONFIGS))
def test_dataset_and_inferencer_give_equal_samples(kind, lyft_data_root, tmp_path):
    path = osp.join(REPO, 'configs', CONFIGS[kind])
    cfg = load_config(path, dict(data_root=lyft_data_root))
    init_default_scope('mmdet3d')
    dataset = DATASETS.build(copy.deepcopy(cfg.test_dataloader.dataset))
    ckpt = random_checkpoint(path, str(tmp_path / 'random.pth'), lyft_data_root)
    inf = AsyncDepthInferencer(cfg, ckpt, device='cpu')
    infos = mmengine.load(dataset.ann_file)['data_list']
    ncam = len(infos[0]['images'])
    raw = osp.join(lyft_data_root, 'synthtown-lyft', 'v1.01-train')
    for i in (0, len(infos) - 1):
        got = inf._samples(frame_input(infos[i], raw))
        idx = range(i * ncam, (i + 1) * ncam) if kind == 'mono' else [i]
        want = [dataset.get_data_info(j) for j in idx]
        assert len(got) == len(want) == (ncam if kind == 'mono' else 1)
        for g, w in zip(got, want):
            shared = set(w) - DATASET_ONLY
            assert shared <= set(g), f'inferencer sample lacks {shared - set(g)}'
            assert set(g) - set(w) <= {'box_type_3d', 'box_mode_3d', 'past_traversals',
                                       'lidar_points', 'sample_idx', 'frame_sample_idx',
                                       'instances'}
            for k in shared:
                _equal(w[k], g[k], f'frame {i} {k}')
            assert g['sample_idx'] == w['sample_idx'] == infos[i]['sample_idx']
            np.testing.assert_array_equal(g['lidar_points']['lidar2ego'],
                                          w['lidar_points']['lidar2ego'])
        if kind == 'mono':
            assert [g['cam_name'] for g in got] == list(infos[i]['images'])


def test_a_monocular_frame_gives_one_sample_per_camera_with_its_matrices():
    k = np.array([[100.0, 0, 50], [0, 100, 40], [0, 0, 1]])
    l2c = [np.eye(4), np.diag([1.0, -1, -1, 1])]
    info = dict(sample_idx=7, token='t', ego2global=np.eye(4).tolist(),
                lidar_points=dict(lidar2ego=np.diag([1.0, 1, 1, 1]).tolist()),
                images={c: dict(img_path=f'{c}.jpg', cam2img=k.tolist(),
                                lidar2cam=m.tolist()) for c, m in zip('AB', l2c)},
                cam_instances=dict(B=[dict(bbox_label_3d=0)]))
    out = frame_samples(copy.deepcopy(info), mono=True, traversal_store='S')
    assert [s['cam_name'] for s in out] == ['A', 'B']
    assert [list(s['images']) for s in out] == [['A'], ['B']]
    assert [len(s['instances']) for s in out] == [0, 1]
    np.testing.assert_array_equal(out[1]['lidar2cam'], l2c[1])
    assert out[0]['ori_cam2img'].dtype == np.float64
    out[0]['cam2img'][0, 0] = 1.0               # an image transform edits cam2img in place
    assert out[0]['ori_cam2img'][0, 0] == 100.0
    assert all(s['frame_sample_idx'] == 7 and s['traversal_store'] == 'S' and
               s['past_traversals'] == [] for s in out)
    with pytest.raises(KeyError, match="'t'.*'ego2global'"):
        frame_samples({k: v for k, v in info.items() if k != 'ego2global'}, mono=True)


class _MemoryBackend(BaseStorageBackend):
    """An object store in memory (a backend other than the local disk)."""
    files: dict = {}

    def __init__(self, **kwargs):
        pass

    def get(self, filepath):
        return self.files[str(filepath)]

    def get_text(self, filepath, encoding='utf-8'):
        return self.get(filepath).decode(encoding)

    def isfile(self, filepath):
        return str(filepath) in self.files

    def isdir(self, filepath):
        return any(k.startswith(str(filepath).rstrip('/') + '/') for k in self.files)

    def exists(self, filepath):
        return self.isfile(filepath) or self.isdir(filepath)


# mmengine's BaseDataset reads the info file by its URI's prefix, the check by backend_args
fileio.register_backend('asyncdepth-memory-test', _MemoryBackend, force=True,
                        prefixes='memtest')


def test_the_info_file_is_checked_through_the_datasets_storage_backend(lyft_data_root):
    """An info file on an object store loads; one absent there gets the missing-file
    message (the local disk is never asked)."""
    ds_cfg = copy.deepcopy(load_config(
        osp.join(REPO, 'configs', CONFIGS['mono']),
        dict(data_root=lyft_data_root)).test_dataloader.dataset)
    local = osp.join(ds_cfg.data_root, ds_cfg.ann_file)
    remote = 'memtest://bucket/prepared/lyft_infos_test.pkl'
    _MemoryBackend.files = {remote: open(local, 'rb').read()}
    ds_cfg.update(data_root='', ann_file=remote,
                  backend_args=dict(backend='asyncdepth-memory-test'))
    init_default_scope('mmdet3d')
    dataset = DATASETS.build(copy.deepcopy(ds_cfg))
    frames = mmengine.load(local)['data_list']
    assert len(dataset) == len(frames) * len(frames[0]['images'])     # one per camera
    ds_cfg.ann_file = 'memtest://bucket/prepared/lyft_infos_val.pkl'
    with pytest.raises(FileNotFoundError, match='info file memtest://bucket/prepared/'
                       'lyft_infos_val.pkl not found; make it with tools/create_data.py'):
        DATASETS.build(ds_cfg)
    _MemoryBackend.files['memtest://bucket/prepared.partial/x'] = b''
    with pytest.raises(FileNotFoundError, match=r'prepared\.partial exists'):
        DATASETS.build(ds_cfg)
