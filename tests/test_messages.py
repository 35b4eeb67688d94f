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


def _synthtown_dataset_cfg(data_root, split='test', **knobs):
    """The SynthTown AsyncDepth config's dataset of ``split``, knobs applied."""
    import os.path as osp

    from conftest import REPO
    from mmengine.config import Config
    from mmengine.registry import init_default_scope

    from asyncdepth_plugin.engine import apply_knobs
    init_default_scope('mmdet3d')
    cfg = Config.fromfile(osp.join(REPO, 'configs', 'asyncdepth', 'fcos3d-asyncdepth_r18-'
                                   'scratch_fpn_head-gn_1xb4-3000it_synthtown-lyft-mono3d.py'))
    cfg.merge_from_dict(dict(data_root=data_root, **knobs))
    return apply_knobs(cfg)[f'{split}_dataloader'].dataset


def test_a_truncated_image_names_the_file(prepared_lyft, synthtown_lyft, tmp_path):
    import os
    import subprocess
    raw = tmp_path / 'data' / 'synthtown-lyft'
    raw.parent.mkdir()
    subprocess.run(['cp', '-al', synthtown_lyft[0], str(raw)], check=True)
    os.symlink(prepared_lyft[1], tmp_path / 'data' / 'lyft-resplit')
    dataset = DATASETS.build(_synthtown_dataset_cfg(str(tmp_path / 'data') + '/'))
    victim = dataset.get_data_info(0)['images']
    victim = next(iter(victim.values()))['img_path']
    data = open(victim, 'rb').read()
    os.remove(victim)                               # a hard link: do not edit the original
    open(victim, 'wb').write(data[:200])            # cut short
    with pytest.raises(ValueError, match=rf'image {victim} cannot be decoded \(a truncated '
                                         r'or corrupt file; sample 0 of \S+lyft_infos_test\.pkl'):
        dataset[0]
    assert dataset[1]['inputs']['img'].shape[0] == 3          # the others still load


def test_an_info_file_without_samples_is_named(tmp_path):
    ann = str(tmp_path / 'lyft_infos_train.pkl')
    mmengine.dump(dict(metainfo=dict(classes=['car']), data_list=[]), ann)
    for load_type in ('frame_based', 'mv_image_based'):
        with pytest.raises(ValueError, match=rf'info file {ann} has no sample \(its data_list '
                                             r'is empty\): make it again'):
            DATASETS.build(dict(type='LyftResplitDataset', ann_file=ann, pipeline=[],
                                load_type=load_type))


@pytest.mark.parametrize('knob', ['past_noise', 'train_past_noise'])
def test_a_negative_noise_seed_names_the_key_when_the_dataset_is_built(knob, lyft_data_root):
    split = 'train' if knob.startswith('train') else 'test'
    cfg = _synthtown_dataset_cfg(lyft_data_root, split,
                                 **{knob: dict(sigma_t=0.5, sigma_r=1.0, seed=-1)})
    with pytest.raises(ValueError, match=r'PastTraversalNoise seed must be None or an integer '
                                         r'>= 0, got -1 \(the knobs past_noise\.seed / '
                                         r'train_past_noise\.seed'):
        DATASETS.build(cfg)


def test_an_out_on_a_mount_point_is_refused_before_any_work():
    from asyncdepth_plugin.utils.output_dir import check_out_dir
    # /proc: a mount point on every Linux; the final rename could never replace it
    with pytest.raises(FileExistsError, match=r"output '/proc' is a mount point: .*renamed "
                                              r'to it last.*give a folder inside it'):
        check_out_dir('/proc', overwrite=True)


def test_a_failed_final_rename_names_both_folders_and_keeps_the_output(tmp_path):
    from asyncdepth_plugin.utils.output_dir import begin_partial, publish_partial
    out = str(tmp_path / 'out')
    work = begin_partial(out, dict(what='test'))
    (tmp_path / 'out.partial' / 'result.txt').write_text('done')
    (tmp_path / 'out.partial' / '.result.txt.x1y2.tmp').write_text('half')
    elsewhere = str(tmp_path / 'gone' / 'out')             # a parent that does not exist
    with pytest.raises(OSError, match=rf'cannot rename the finished output {work} to '
                                      rf'{elsewhere} .*the complete output is in {work}'):
        publish_partial(work, elsewhere)
    assert sorted(p.name for p in (tmp_path / 'out.partial').iterdir()) == ['result.txt']
