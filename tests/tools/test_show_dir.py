"""tools/test.py CONFIG CKPT --show-dir DIR: one picture per test sample, drawn by the
plugin's visualizer (image with boxes | past-depth panel | bird's-eye view), with a
2-iteration checkpoint trained on the tiny SynthTown fixture."""
import glob
import os.path as osp

import mmcv
import numpy as np
import pytest
from conftest import REPO, run_python

CONFIG = osp.join(REPO, 'configs', 'asyncdepth', 'fcos3d-asyncdepth_r18-scratch_fpn_head-gn_'
                  '1xb4-3000it_synthtown-lyft-mono3d.py')
SAMPLES = 4


@pytest.mark.slow
def test_show_dir_writes_one_picture_per_sample_with_the_past_depth_panel(
        lyft_data_root, tmp_path):
    work = tmp_path / 'train'
    run_python(['tools/train.py', CONFIG, '--work-dir', str(work), '--cfg-options',
                f'data_root={lyft_data_root}', 'max_iters=2', 'train_cfg.val_begin=100'],
               timeout=600)
    ckpt = work / 'iter_2.pth'
    assert ckpt.is_file()
    test_work = tmp_path / 'test'
    run_python(['tools/test.py', CONFIG, str(ckpt), '--work-dir', str(test_work),
                '--show-dir', 'pictures', '--task', 'mono_det', '--cfg-options',
                f'data_root={lyft_data_root}', f'test_dataloader.dataset.indices={SAMPLES}'],
               timeout=600)
    pictures = sorted(glob.glob(osp.join(str(test_work), '*', 'pictures', '*.png')))
    # one per sample (a camera image of a frame each), in one folder
    assert len(pictures) == SAMPLES
    assert len({osp.dirname(p) for p in pictures}) == 1
    for path in pictures:
        pic = mmcv.imread(path)
        h, w = pic.shape[:2]
        img_w = (w - h) // 2                       # image | past depth | square BEV
        image, depth = pic[:, :img_w].astype(int), pic[:, img_w:2 * img_w].astype(int)
        assert 2 * img_w + h == w
        # the past-depth panel is the dimmed image with coloured depth points drawn on it:
        # strongly saturated pixels that the image itself does not have
        def saturated(a):
            return (a.max(2) - a.min(2)) > 120
        assert saturated(depth).mean() > saturated(image).mean() + 0.05, path
        assert not np.array_equal(image, depth)
