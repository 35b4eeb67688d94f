"""tools/infer.py (:func:`~asyncdepth_plugin.apis.run_drive`) on a held-out SynthTown
drive: predictions (one JSON per drive), a video, the latency per stage."""
import json
import os
import os.path as osp
import subprocess
import sys

import mmengine
import pytest
from conftest import FAST_NMS, REPO, random_checkpoint

from asyncdepth_plugin.apis import drive_frames, run_drive, summarise_latency

AD = osp.join(REPO, 'configs', 'asyncdepth',
              'fcos3d-asyncdepth_r18-scratch_fpn_head-gn_1xb4-3000it_synthtown-lyft-mono3d.py')
BASE = osp.join(REPO, 'configs', 'fcos3d',
                'fcos3d_r18-scratch_fpn_head-gn_1xb4-3000it_synthtown-lyft-mono3d.py')
FAST = FAST_NMS


def _drive_with_past(info_file):
    """The test drive with the most frames that have a past traversal (ties: by name)."""
    count = {}
    for f in mmengine.load(info_file)['data_list']:
        count[f['scene']] = count.get(f['scene'], 0) + bool(f['past_traversals'])
    return max(sorted(count), key=lambda s: count[s])


def test_infer_writes_predictions_video_and_latency(prepared_lyft_past, lyft_map, tmp_path):
    raw, out, _ = prepared_lyft_past
    root = tmp_path / 'data'
    root.mkdir()
    os.symlink(raw, root / 'synthtown-lyft')
    os.symlink(out, root / 'synthtown-lyft-resplit')
    data_root = str(root) + '/'
    ad = random_checkpoint(AD, str(tmp_path / 'ad.pth'), data_root)
    base = random_checkpoint(BASE, str(tmp_path / 'base.pth'), data_root)
    scene = _drive_with_past(osp.join(out, 'lyft_infos_test.pkl'))
    dest = tmp_path / 'drive'
    proc = subprocess.run(
        [sys.executable, 'tools/infer.py', AD, ad, '--map', lyft_map, '--drive', scene,
         '--out', str(dest), '--baseline', BASE, base, '--max-frames', '2', '--device',
         'cpu', '--still', str(dest / 'still.png'), '--score-thr', '0', '--cfg-options',
         f'data_root={data_root}'] + FAST,
        cwd=REPO, capture_output=True, text=True, timeout=900,
        env=dict(os.environ, PYTHONPATH=REPO))
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert 'query' in proc.stdout and 'render' in proc.stdout and 'model' in proc.stdout
    assert 'drive ' + scene in proc.stderr                 # the progress bar
    preds = json.load(open(dest / f'{scene}.predictions.json'))
    assert preds['scene'] == scene and len(preds['frames']) == 2
    f0 = preds['frames'][0]
    assert len(f0['bboxes_3d_lidar']) == len(f0['scores_3d']) == len(f0['cams']) > 0
    assert f0['baseline'] is not None and f0['baseline']['traversals'] == []
    assert f0['num_traversals'] == len(f0['traversals'])
    video = dest / f'{scene}.mp4'
    assert video.stat().st_size > 1000
    assert not [p for p in os.listdir(dest) if p.startswith('.')]     # no temp left
    import cv2
    cap = cv2.VideoCapture(str(video))
    n = 0
    while cap.read()[0]:
        n += 1
    assert n == 2
    still = cv2.imread(str(dest / 'still.png'))
    assert still is not None and still.shape[1] > 2 * still.shape[0]
    bad = subprocess.run([sys.executable, 'tools/infer.py', AD, ad, '--map', lyft_map,
                          '--drive', 'nowhere', '--out', str(tmp_path / 'x'),
                          '--cfg-options', f'data_root={data_root}'],
                         cwd=REPO, capture_output=True, text=True, timeout=600,
                         env=dict(os.environ, PYTHONPATH=REPO))
    assert bad.returncode == 2 and "drive 'nowhere'" in bad.stderr


def test_drive_frames_in_time_order_and_latency_per_stage():
    infos = [dict(scene='b', timestamp=2.0), dict(scene='a', timestamp=1.0),
             dict(scene='b', timestamp=1.0)]
    assert [f['timestamp'] for f in drive_frames(infos, 'b')] == [1.0, 2.0]
    with pytest.raises(ValueError, match=r"drive 'c' .*\['a', 'b'\]"):
        drive_frames(infos, 'c')
    lat = summarise_latency([dict(model=10.0, query=1.0), dict(model=30.0)])
    assert lat['model'] == dict(mean=20.0, p50=20.0, p95=29.0)
    assert lat['query']['mean'] == 0.5                     # a frame without it counts 0


def test_run_drive_is_still_importable_from_the_visualization():
    # the study project imports it from its old module
    from asyncdepth_plugin.visualization.drive import run_drive as old
    assert old is run_drive
