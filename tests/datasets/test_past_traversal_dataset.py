"""LyftResplitDataset / Ithaca365Dataset: multi-view and monocular, past traversals reach
the pipeline, in test mode no sample is ever replaced, and a monocular loader on
frame-based samples names the load type to use."""
import os.path as osp

import mmengine
import numpy as np
import pytest
from conftest import synthtown_dataset_cfg
from mmdet3d.registry import DATASETS
from mmdet3d.structures import CameraInstance3DBoxes, LiDARInstance3DBoxes

import asyncdepth_plugin  # noqa: F401


def build(kind, raw_root, out, split, load_type, test_mode=True, **kw):
    name = 'lyft' if kind == 'LyftResplitDataset' else 'ithaca365'
    data_root = osp.join(raw_root, 'v1.01-train') if name == 'lyft' else raw_root
    return DATASETS.build(dict(type=kind, data_root=data_root,
                               ann_file=osp.join(out, f'{name}_infos_{split}.pkl'),
                               load_type=load_type, test_mode=test_mode, **{'pipeline': [], **kw}))


@pytest.mark.parametrize('kind', ['LyftResplitDataset', 'Ithaca365Dataset'])
def test_frame_based_samples_carry_past_traversals(kind, prepared_lyft, prepared_ithaca):
    raw, out, _ = prepared_lyft if kind == 'LyftResplitDataset' else prepared_ithaca
    ds = build(kind, raw, out, 'test', 'frame_based')
    infos = mmengine.load(ds.ann_file)['data_list']
    assert len(ds) == len(infos)
    s = ds[0]
    assert s['past_traversals'] == infos[0]['past_traversals']
    assert osp.isdir(s['traversal_store'])
    assert osp.isfile(s['lidar_points']['lidar_path'])
    assert all(osp.isfile(img['img_path']) for img in s['images'].values())
    np.testing.assert_allclose(s['lidar2global'], np.asarray(infos[0]['ego2global']) @
                               np.asarray(infos[0]['lidar_points']['lidar2ego']))
    assert isinstance(s['eval_ann_info']['gt_bboxes_3d'], LiDARInstance3DBoxes)
    assert ds.metainfo['classes'] == (('car', 'truck', 'bus', 'bicycle', 'pedestrian')
                                      if kind == 'LyftResplitDataset' else ('car', 'pedestrian'))


def test_monocular_samples_one_per_camera(prepared_lyft):
    raw, out, _ = prepared_lyft
    ds = build('LyftResplitDataset', raw, out, 'train', 'mv_image_based', test_mode=False,
               filter_empty_gt=False)
    infos = mmengine.load(ds.ann_file)['data_list']
    assert len(ds) == 6 * len(infos)
    cams = [ds.get_data_info(i)['cam_name'] for i in range(6)]
    assert len(set(cams)) == 6
    frame = infos[0]
    for i in range(6):
        s = ds.get_data_info(i)
        assert s['sample_idx'] == frame['sample_idx']          # the metric merges by it
        assert s['token'] == frame['token']                    # and matches by this
        assert list(s['images']) == [s['cam_name']]
        assert s['past_traversals'] == frame['past_traversals']
        ann = s['ann_info']
        assert isinstance(ann['gt_bboxes_3d'], CameraInstance3DBoxes)
        assert len(ann['gt_bboxes_3d']) == len(frame['cam_instances'][s['cam_name']])
        assert ann['centers_2d'].shape == (len(ann['gt_bboxes_3d']), 2)
    assert sum(len(ds.get_data_info(i)['ann_info']['gt_labels_3d']) for i in range(60)) > 0


def test_test_mode_never_replaces_a_sample(prepared_lyft):
    raw, out, _ = prepared_lyft
    ds = build('LyftResplitDataset', raw, out, 'test', 'frame_based', filter_empty_gt=True)
    infos = mmengine.load(ds.ann_file)['data_list']
    tokens = [ds[i]['token'] for i in range(len(ds))]
    assert tokens == [f['token'] for f in infos]


def test_bad_load_type_is_refused(prepared_lyft):
    raw, out, _ = prepared_lyft
    with pytest.raises(ValueError, match='load_type'):
        build('LyftResplitDataset', raw, out, 'test', 'per_camera')


def _infos_with_counts(out, tmp_path, counts):
    """The Ithaca365 training infos with the first cam0 instances of a frame (and its first
    frame instances) given these point counts and the others 100, written to tmp_path."""
    infos = mmengine.load(osp.join(out, 'ithaca365_infos_train.pkl'))
    frame = next(f for f in infos['data_list'] if len(f['cam_instances']['cam0']) >= 3)
    for key in ('cam_instances', 'instances'):
        insts = frame[key]['cam0'] if key == 'cam_instances' else frame[key]
        for i, inst in enumerate(insts):
            inst['num_lidar_pts'] = counts[i] if i < len(counts) else 100
    path = str(tmp_path / 'infos.pkl')
    mmengine.dump(infos, path)
    return path, frame


@pytest.mark.parametrize('load_type', ['mv_image_based', 'frame_based'])
def test_min_lidar_pts_drops_the_training_targets_no_lidar_point_fell_on(
        load_type, prepared_ithaca, tmp_path):
    raw, out, _ = prepared_ithaca
    path, frame = _infos_with_counts(out, tmp_path, [0, -1, 3])
    key = 'cam_instances' if load_type == 'mv_image_based' else 'instances'
    insts = frame[key]['cam0'] if key == 'cam_instances' else frame[key]

    def targets(min_pts, test_mode=False):
        ds = DATASETS.build(dict(type='Ithaca365Dataset', data_root=raw, ann_file=path,
                                 load_type=load_type, test_mode=test_mode, pipeline=[],
                                 filter_empty_gt=False, min_lidar_pts=min_pts,
                                 traversal_store=osp.join(out, 'traversal_store')))
        i = next(i for i in range(len(ds)) if ds.get_data_info(i)['token'] == frame['token']
                 and ds.get_data_info(i).get('cam_name', 'cam0') == 'cam0')
        s = ds.get_data_info(i)
        return s['eval_ann_info' if test_mode else 'ann_info']['gt_bboxes_3d'].tensor.numpy()

    def bottoms(rows):
        return [np.asarray(r['bbox_3d'][:3]) for r in rows if r['bbox_label_3d'] >= 0]

    every = targets(0)
    assert len(every) == len(bottoms(insts))
    kept = targets(2)                       # 0 dropped, -1 (unknown) and 3 kept
    want = bottoms([r for r in insts if r['num_lidar_pts'] >= 2 or r['num_lidar_pts'] < 0])
    assert len(kept) == len(every) - 1 == len(want)
    np.testing.assert_allclose(kept[:, :3], np.stack(want), atol=1e-5)
    assert len(targets(2, test_mode=True)) == len(every)      # the test split is untouched


def test_min_lidar_pts_refuses_old_infos_and_bad_values(prepared_ithaca, tmp_path):
    raw, out, _ = prepared_ithaca
    infos = mmengine.load(osp.join(out, 'ithaca365_infos_train.pkl'))
    frame = next(f for f in infos['data_list'] if f['cam_instances']['cam0'])
    for inst in frame['cam_instances']['cam0']:
        del inst['num_lidar_pts']                   # as written before they carried it
    path = str(tmp_path / 'old.pkl')
    mmengine.dump(infos, path)
    cfg = dict(type='Ithaca365Dataset', data_root=raw, ann_file=path,
               load_type='mv_image_based', test_mode=False, pipeline=[],
               filter_empty_gt=False, traversal_store=osp.join(out, 'traversal_store'))
    with pytest.raises(ValueError, match=rf"old.pkl: sample '{frame['token']}'.*create_data"):
        DATASETS.build(dict(cfg, min_lidar_pts=1))
    assert len(DATASETS.build(dict(cfg, min_lidar_pts=0))) > 0    # the default reads them
    with pytest.raises(ValueError, match='min_lidar_pts'):
        DATASETS.build(dict(cfg, min_lidar_pts=-1))


def test_a_mono_image_loader_on_frame_based_samples_says_which_load_type(tmp_path):
    with pytest.raises(ValueError, match="LoadImageFromFileMono3D.*load_type='mv_image_based'"):
        DATASETS.build(dict(type='LyftResplitDataset', ann_file=str(tmp_path / 'none.pkl'),
                            load_type='frame_based',
                            pipeline=[dict(type='LoadImageFromFileMono3D')]))



def test_a_truncated_image_names_the_file(prepared_lyft, synthtown_lyft, tmp_path):
    import os
    import subprocess
    raw = tmp_path / 'data' / 'synthtown-lyft'
    raw.parent.mkdir()
    subprocess.run(['cp', '-al', synthtown_lyft[0], str(raw)], check=True)
    os.symlink(prepared_lyft[1], tmp_path / 'data' / 'synthtown-lyft-resplit')
    dataset = DATASETS.build(synthtown_dataset_cfg(str(tmp_path / 'data') + '/'))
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


def test_a_missing_info_file_names_what_to_run_and_the_data_root_trap(tmp_path):
    ann = str(tmp_path / 'lyft_infos_train.pkl')
    with pytest.raises(FileNotFoundError) as err:
        DATASETS.build(dict(type='LyftResplitDataset', ann_file=ann, pipeline=[]))
    text = str(err.value)
    assert ann in text and 'tools/create_data.py' in text
    assert 'dataset.data_root' in text and "plugin's tools" in text
    (tmp_path / 'x.partial').mkdir()
    with pytest.raises(FileNotFoundError, match='was interrupted, run it again'):
        DATASETS.build(dict(type='LyftResplitDataset', ann_file=str(tmp_path / 'x' / 'i.pkl'),
                            pipeline=[]))


def _mm_log():
    """The warnings and infos mmengine's current logger receives (a list, filled)."""
    import logging

    from mmengine.logging import MMLogger
    seen = []

    class Keep(logging.Handler):
        def emit(self, record):
            seen.append(record.getMessage())
    logger = MMLogger.get_current_instance()
    handler = Keep(level=logging.INFO)
    logger.addHandler(handler)
    return seen, lambda: logger.removeHandler(handler)


def test_infos_of_another_dataset_are_refused_naming_both(prepared_lyft, prepared_ithaca):
    """Ithaca365 infos under the Lyft dataset class (and the other way round): refused
    when the dataset is built, naming the file, what it holds and what the class reads."""
    ithaca = osp.join(prepared_ithaca[1], 'ithaca365_infos_test.pkl')
    with pytest.raises(ValueError, match=rf"info file {ithaca} holds ithaca365 data \("
                                         r"metainfo dataset='ithaca365', cameras \[.*\], "
                                         r"source 'synthtown'\), but the config's dataset "
                                         r'LyftResplitDataset reads lyft info files'):
        DATASETS.build(dict(type='LyftResplitDataset', ann_file=ithaca, pipeline=[],
                            load_type='mv_image_based', test_mode=True))
    lyft = osp.join(prepared_lyft[1], 'lyft_infos_test.pkl')
    with pytest.raises(ValueError, match=r'holds lyft data .* Ithaca365Dataset reads '
                                         r'ithaca365 info files'):
        DATASETS.build(dict(type='Ithaca365Dataset', ann_file=lyft, pipeline=[],
                            test_mode=True))


def test_a_missing_image_is_told_apart_from_a_corrupt_one(prepared_lyft, synthtown_lyft,
                                                          tmp_path):
    import os
    import subprocess
    raw = tmp_path / 'data' / 'synthtown-lyft'
    raw.parent.mkdir()
    subprocess.run(['cp', '-al', synthtown_lyft[0], str(raw)], check=True)
    os.symlink(prepared_lyft[1], tmp_path / 'data' / 'synthtown-lyft-resplit')
    dataset = DATASETS.build(synthtown_dataset_cfg(str(tmp_path / 'data') + '/'))
    victim = next(iter(dataset.get_data_info(0)['images'].values()))['img_path']
    os.remove(victim)
    with pytest.raises(ValueError, match=rf'image {victim} not found \(sample 0 of \S+lyft_'
                                         r'infos_test\.pkl, an info file of lyft data.*'
                                         r'check data_root / raw_prefix') as err:
        dataset[0]
    assert 'cannot be decoded' not in str(err.value)


def test_a_traversal_count_above_the_infos_is_logged_with_their_maximum(prepared_lyft):
    ann = osp.join(prepared_lyft[1], 'lyft_infos_test.pkl')
    most = max(len(f['past_traversals']) for f in mmengine.load(ann)['data_list'])
    seen, done = _mm_log()
    try:
        for n in (most, most + 4):
            DATASETS.build(dict(type='LyftResplitDataset', ann_file=ann, test_mode=True,
                                pipeline=[dict(type='LoadPastTraversals', num_traversals=n)]))
    finally:
        done()
    over = [m for m in seen if 'is above the' in m]
    assert len(over) == 1, seen
    assert over[0].startswith(f'LoadPastTraversals num_traversals={most + 4} ')
    assert f'the {most} past traversals the samples of {ann} hold at most' in over[0]


def test_samples_without_traversals_are_counted_and_logged(prepared_lyft_past):
    from asyncdepth_plugin.datasets.info_checks import traversal_summary
    ann = osp.join(prepared_lyft_past[1], 'lyft_infos_test.pkl')
    frames = mmengine.load(ann)['data_list']
    none = sum(not f['past_traversals'] for f in frames)
    assert 0 < none < len(frames)                   # the fixture has both kinds
    seen, done = _mm_log()
    try:
        dataset = DATASETS.build(dict(type='LyftResplitDataset', ann_file=ann, pipeline=[],
                                      test_mode=True))
    finally:
        done()
    assert dataset.traversal_counts['samples'] == len(frames)
    assert dataset.traversal_counts['without_traversals'] == none
    assert [m for m in seen if m.startswith(f'{none} of {len(frames)} samples of {ann} have '
                                            "no past traversal (history 'past'")], seen
    assert traversal_summary(dataset, 'evaluated').startswith(
        f'{none} of {len(frames)} samples evaluated had no past traversal')
