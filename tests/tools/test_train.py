"""tools/train.py then tools/test.py on a checkpoint: the metric runs in the Runner's test loop."""
import glob
import json
import os.path as osp

from conftest import SMOKE_R18, run_python


def test_train_then_test_with_the_asyncdepth_metric(tmp_path):
    work, infos = tmp_path / 'work', str(tmp_path / 'infos_test.pkl')
    data_opts = [f'test_dataloader.dataset.info_file={infos}', f'test_evaluator.ann_file={infos}',
                 f'val_dataloader.dataset.info_file={infos}', f'val_evaluator.ann_file={infos}',
                 'test_dataloader.dataset.num_samples=3']
    run_python(['tools/train.py', SMOKE_R18, '--work-dir', str(work), '--cfg-options',
                'train_cfg.max_iters=1', 'train_cfg.val_interval=100',
                'default_hooks.checkpoint.interval=1'] + data_opts, timeout=300)
    ckpt = work / 'iter_1.pth'
    assert ckpt.is_file()
    test_work = tmp_path / 'test'
    out = run_python(['tools/test.py', SMOKE_R18, str(ckpt), '--work-dir', str(test_work),
                      '--cfg-options', 'model.test_cfg.score_thr=0.0',
                      'test_evaluator.camera_merge.score_thr=0.0'] + data_opts,
                     timeout=300)
    assert 'AsyncDepth/mAP' in out.stdout + out.stderr
    reports = glob.glob(osp.join(str(test_work), '*', 'asyncdepth_eval', 'metrics.json'))
    assert len(reports) == 1
    res = json.load(open(reports[0]))
    assert set(res['mAP']) == {'0-30', '30-50', '0-50'}
    # 3 test frames with 1..4 boxes each, all within 30 m
    assert 3 <= sum(res['num_gt']['0-50'].values()) <= 12
    assert sum(res['num_pred']['0-50'].values()) > 0
    assert glob.glob(osp.join(osp.dirname(reports[0]), 'pr_car_0-50.png'))
