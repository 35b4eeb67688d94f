"""AsyncDepthInferencer: on SynthTown test frames, its predictions are the test pipeline's
(dataset + model.test_step, as tools/test.py runs them) with the same checkpoint, the map
giving the traversals that the (history='past') index gave."""
import copy
import os
import os.path as osp

import mmengine
import numpy as np
import pytest
import torch
from mmdet3d.registry import DATASETS, MODELS
from mmengine.dataset import pseudo_collate
from mmengine.registry import init_default_scope

from asyncdepth_plugin.apis import AsyncDepthInferencer, frame_input
from asyncdepth_plugin.engine import load_config

CFG = osp.join(osp.dirname(__file__), '..', '..', 'configs')
CONFIGS = {
    'fcos3d-asyncdepth': 'asyncdepth/fcos3d-asyncdepth_r18-scratch_fpn_head-gn_1xb4-3000it_'
                         'synthtown-lyft-mono3d.py',
    'fcos3d': 'fcos3d/fcos3d_r18-scratch_fpn_head-gn_1xb4-3000it_synthtown-lyft-mono3d.py',
    'lss-asyncdepth': 'asyncdepth/lss-asyncdepth_r18-scratch_resnet-bev_centerhead_1xb2-3000it_'
                      'synthtown-lyft.py',
    'lss': 'lss/lss_r18-scratch_resnet-bev_centerhead_1xb2-3000it_synthtown-lyft.py',
}


@pytest.fixture(scope='module')
def past_data_root(prepared_lyft_past, tmp_path_factory):
    raw, out, _ = prepared_lyft_past
    root = tmp_path_factory.mktemp('data_past')
    os.symlink(raw, root / 'synthtown-lyft')
    os.symlink(out, root / 'synthtown-lyft-resplit')
    return str(root) + '/'


def random_checkpoint(cfg, path):
    init_default_scope('mmdet3d')
    torch.manual_seed(0)
    model = MODELS.build(copy.deepcopy(cfg.model))
    torch.save(dict(state_dict=model.state_dict(), meta={}), path)
    return path


@pytest.mark.parametrize('name', list(CONFIGS))
def test_inferencer_equals_the_test_pipeline(name, past_data_root, lyft_map, tmp_path):
    cfg = load_config(osp.join(CFG, CONFIGS[name]), dict(data_root=past_data_root))
    ckpt = random_checkpoint(cfg, str(tmp_path / 'random.pth'))
    inf = AsyncDepthInferencer(cfg, ckpt, map_dir=lyft_map if 'asyncdepth' in name else None,
                               device='cpu')
    assert inf.uses_map == ('asyncdepth' in name)
    dataset = DATASETS.build(copy.deepcopy(cfg.test_dataloader.dataset))
    infos = mmengine.load(osp.join(past_data_root, 'synthtown-lyft-resplit', 'lyft_infos_test.pkl'))
    frames = infos['data_list']
    # frames with two or more traversals, one with none (masked), spread over the drives
    picks = [i for i, f in enumerate(frames) if len(f['past_traversals']) >= 2][::40][:2]
    picks += [next(i for i, f in enumerate(frames) if not f['past_traversals'])]
    mono = 'fcos3d' in name
    ncam = len(frames[0]['images'])
    raw = osp.join(past_data_root, 'synthtown-lyft', 'v1.01-train')
    for i in picks:
        f = frames[i]
        got = inf(frame_input(f, raw))['predictions'][0]
        if 'asyncdepth' in name:
            assert [t['frames'] for t in got['traversals']] == \
                [t['frames'] for t in f['past_traversals']][:5]
            assert set(got['latency_ms']) >= {'query', 'render', 'model'}
        idx = range(i * ncam, (i + 1) * ncam) if mono else [i]
        want = []
        for j in idx:
            with torch.no_grad():
                want += inf.model.test_step(pseudo_collate([dataset[j]]))
        key = 'bboxes_3d_cam' if mono else 'bboxes_3d_lidar'
        ref = torch.cat([w.pred_instances_3d.bboxes_3d.tensor[:, :7] for w in want]).numpy()
        np.testing.assert_allclose(got[key], ref, rtol=1e-5, atol=1e-5)
        np.testing.assert_allclose(got['scores_3d'], torch.cat(
            [w.pred_instances_3d.scores_3d for w in want]).numpy(), rtol=1e-5, atol=1e-6)
        assert got['labels_3d'].tolist() == torch.cat(
            [w.pred_instances_3d.labels_3d for w in want]).tolist()
        assert len(got['bboxes_3d_lidar']) == len(got['bboxes_3d_cam']) == len(got['cams'])
        # the two frames of a box agree: the LiDAR box moved into its camera
        if len(got['cams']):
            k = 0
            l2c = np.asarray(f['images'][got['cams'][k]]['lidar2cam'])
            c = l2c @ np.r_[got['bboxes_3d_lidar'][k, :3], 1.0]
            cam_bottom = got['bboxes_3d_cam'][k, :3]
            np.testing.assert_allclose(c[:3], cam_bottom, atol=1e-3)


def test_an_asyncdepth_config_without_a_map_is_refused(tmp_path, past_data_root):
    cfg = load_config(osp.join(CFG, CONFIGS['fcos3d-asyncdepth']),
                      dict(data_root=past_data_root))
    ckpt = random_checkpoint(cfg, str(tmp_path / 'random.pth'))
    with pytest.raises(ValueError, match='traversal map'):
        AsyncDepthInferencer(cfg, ckpt, device='cpu')


@pytest.fixture(scope='module')
def baseline_inferencer(past_data_root, tmp_path_factory):
    """The FCOS3D baseline (no map) with seeded random weights, and two test frames."""
    cfg = load_config(osp.join(CFG, CONFIGS['fcos3d']),
                      dict(data_root=past_data_root, **{'model.test_cfg.nms_pre': 50,
                                                        'model.test_cfg.max_per_img': 10}))
    ckpt = random_checkpoint(cfg, str(tmp_path_factory.mktemp('ckpt') / 'random.pth'))
    infos = mmengine.load(osp.join(past_data_root, 'synthtown-lyft-resplit',
                                   'lyft_infos_test.pkl'))['data_list']
    raw = osp.join(past_data_root, 'synthtown-lyft', 'v1.01-train')
    frames = [frame_input(f, raw) for f in infos[:2]]
    return cfg, ckpt, frames


def test_the_inferencer_is_an_mmdet3d_inferencer_built_by_name(baseline_inferencer):
    from mmdet3d.apis.inferencers import Base3DInferencer
    from mmdet3d.registry import INFERENCERS as MMDET3D_INFERENCERS

    from asyncdepth_plugin.registry import INFERENCERS
    from asyncdepth_plugin.visualization import AsyncDepthLocalVisualizer
    cfg, ckpt, frames = baseline_inferencer
    # in mmdet3d's registry under both names (mmdet3d 1.4's own lookup first imports a
    # module that does not exist, 'mmdet3d.api.inferencers': build in the plugin's scope,
    # whose registry finds mmdet3d's entries)
    for name in ('AsyncDepthInferencer', 'asyncdepth-det3d'):
        assert MMDET3D_INFERENCERS.module_dict[name] is AsyncDepthInferencer
    inf = INFERENCERS.build(dict(type='asyncdepth-det3d', _scope_='asyncdepth_plugin',
                                 model=cfg, weights=ckpt, device='cpu'))
    assert isinstance(inf, Base3DInferencer)
    classes = tuple(cfg.test_dataloader.dataset.metainfo['classes'])
    assert tuple(inf.model.dataset_meta['classes']) == classes == inf.classes
    assert isinstance(inf.visualizer, AsyncDepthLocalVisualizer)
    assert inf.visualizer.dataset_meta == inf.model.dataset_meta
    with pytest.raises(ValueError, match='unknown argument'):
        inf(frames[0], no_such_option=1)                # dispatched by the *_kwargs sets


def test_batch_size_is_honoured_and_outputs_go_to_out_dir(baseline_inferencer, tmp_path):
    cfg, ckpt, frames = baseline_inferencer
    inf = AsyncDepthInferencer(cfg, ckpt, device='cpu')
    calls = []
    step = inf.model.test_step
    inf.model.test_step = lambda batch: calls.append(len(batch['inputs']['img'])) or step(batch)
    one = inf(frames, batch_size=1)['predictions']
    n = sum(len(f['images']) for f in frames)           # one sample per camera
    assert calls == [1] * n
    calls.clear()
    out = inf(frames, batch_size=4, out_dir=str(tmp_path), return_vis=True,
              pred_score_thr=0.0)
    assert calls == [min(4, n - a) for a in range(0, n, 4)]
    four = out['predictions']
    for a, b in zip(one, four):
        np.testing.assert_allclose(a['scores_3d'], b['scores_3d'], rtol=1e-4, atol=1e-5)
    # pred_out_dir: one JSON per frame, named by its token, holding what was returned
    for f, p in zip(frames, four):
        saved = mmengine.load(str(tmp_path / 'preds' / f'{f["token"]}.json'))
        np.testing.assert_allclose(saved['scores_3d'], p['scores_3d'], rtol=1e-6)
        assert saved['num_traversals'] == 0 and saved['cams'] == p['cams']
    pics = sorted(os.listdir(tmp_path / 'vis_camera'))
    assert pics == sorted(f'{f["token"]}.png' for f in frames)
    assert len(out['visualization']) == 2 and out['visualization'][0].shape[2] == 3
    # score_thr keeps the boxes from that score up in what is returned
    thr = float(np.median(one[0]['scores_3d']))
    kept = inf(frames[0], score_thr=thr)['predictions'][0]
    assert len(kept['scores_3d']) == int((one[0]['scores_3d'] >= thr).sum())
    assert len(kept['bboxes_3d_lidar']) == len(kept['cams']) == len(kept['scores_3d'])
