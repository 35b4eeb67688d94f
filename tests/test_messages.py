"""Errors and log lines name the culprit: the table row, the flag, the sample, the setting."""

import mmengine
import numpy as np
import pytest
import torch
from conftest import lyft_tables_copy, run_python
from mmdet3d.registry import DATASETS, METRICS, TRANSFORMS

from asyncdepth_plugin.datasets import load_lidar_bin
from asyncdepth_plugin.datasets.converters import create_lyft
from asyncdepth_plugin.datasets.traversals.store import StoreError


def test_a_nan_pose_names_the_table_row_and_scene(synthtown_lyft, tmp_path):
    copy, rows = lyft_tables_copy(synthtown_lyft[0], tmp_path, 'ego_pose',
                                  lambda rows: rows[7]['translation'].__setitem__(1, np.nan))
    with pytest.raises(ValueError, match=rf"ego_pose {rows[7]['token']}: non-finite.*"
                                         r'sample_data \w+, scene \S+\)'):
        create_lyft(copy, str(tmp_path / 'out'), progress=False)


def test_a_negative_seed_names_the_flag(tmp_path):
    proc = run_python(['tools/make_synthetic.py', '--seed', '-1', '--out', str(tmp_path / 'w')],
                      timeout=120, check=False)
    assert proc.returncode == 2 and '--seed must be >= 0' in proc.stderr
    assert not (tmp_path / 'w').exists()


def test_a_truncated_file_error_names_the_flag_and_the_keyword(tmp_path):
    path = tmp_path / 'x.bin'
    np.arange(7, dtype=np.float32).tofile(path)
    with pytest.raises(ValueError, match=r"x\.bin.*--on-truncated pad.*on_truncated='pad'"):
        load_lidar_bin(str(path), 5, on_truncated='error')


def test_an_unknown_visible_camera_is_refused_when_built(tmp_path):
    ann = str(tmp_path / 'infos.pkl')
    mmengine.dump(dict(metainfo=dict(classes=['car']), data_list=[
        dict(sample_idx=0, token='f0', images=dict(cam0={}, cam2={}), instances=[])]), ann)
    with pytest.raises(KeyError, match=r"'cam9' is not a camera of .*infos\.pkl.*cam0, cam2"):
        METRICS.build(dict(type='AsyncDepthDetMetric', ann_file=ann, visible_camera='cam9'))
    METRICS.build(dict(type='AsyncDepthDetMetric', ann_file=ann, visible_camera='cam2'))


def test_a_missing_store_frame_names_the_sample(tmp_path):
    load = TRANSFORMS.build(dict(type='LoadPastTraversals', num_traversals=1))
    results = dict(sample_idx=3, token='frame-3', cam_name='CAM_FRONT',
                   traversal_store=str(tmp_path), lidar2global=np.eye(4),
                   past_traversals=[dict(scene='drive-2', frames=['ab' + '0' * 30])])
    with pytest.raises(StoreError, match=r'sample 3 \(frame-3, CAM_FRONT\), past traversal '
                                         r'of scene drive-2: past frame ab0+ is not in'):
        load(results)


def test_a_mono_image_loader_on_frame_based_samples_says_which_load_type(tmp_path):
    with pytest.raises(ValueError, match="LoadImageFromFileMono3D.*load_type='mv_image_based'"):
        DATASETS.build(dict(type='LyftResplitDataset', ann_file=str(tmp_path / 'none.pkl'),
                            load_type='frame_based',
                            pipeline=[dict(type='LoadImageFromFileMono3D')]))


def test_the_checkpoint_loader_logs_its_name(tmp_path, monkeypatch):
    from mmengine.runner import checkpoint
    path = str(tmp_path / 'c.pth')
    torch.save(dict(state_dict=dict(w=torch.zeros(1))), path)
    logged = []
    monkeypatch.setattr(checkpoint, 'print_log', lambda msg, **kw: logged.append(msg))
    checkpoint.CheckpointLoader.load_checkpoint(path)
    assert any('by local_trusted backend' in m for m in logged), logged
