import os
import os.path as osp
import subprocess
import sys

import numpy as np
import pytest

REPO = osp.dirname(osp.dirname(osp.abspath(__file__)))
SMOKE_R101 = osp.join(REPO, 'configs', 'fcos3d',
                      'fcos3d_r101-caffe-dcn_fpn_head-gn_1xb2-20it_random-mono3d.py')
SMOKE_R18 = osp.join(REPO, 'configs', 'fcos3d', 'fcos3d_r18_fpn_head-gn_1xb2-20it_random-mono3d.py')


def run_python(args, timeout, env=None, cwd=REPO, check=True):
    """Run ``python args...`` in a fresh interpreter; with ``check``, fail the test (with
    its output) unless it exits 0."""
    full_env = dict(os.environ)
    full_env.update(env or {})
    proc = subprocess.run([sys.executable] + list(args), cwd=cwd, env=full_env,
                          capture_output=True, text=True, timeout=timeout)
    if check and proc.returncode != 0:
        pytest.fail(f'{args} exited {proc.returncode}\n--- stdout\n{proc.stdout[-4000:]}'
                    f'\n--- stderr\n{proc.stderr[-6000:]}')
    return proc


def lyft_tables_copy(raw_root, tmp_path, table, edit):
    """A hard-linked copy of a SynthTown Lyft tree with one table rewritten by
    ``edit(rows)``; returns (copy root, rows)."""
    import json
    copy = tmp_path / 'lyft'
    subprocess.run(['cp', '-al', raw_root, str(copy)], check=True)
    path = copy / 'v1.01-train' / 'v1.01-train' / f'{table}.json'
    rows = json.loads(path.read_text())
    edit(rows)
    os.remove(path)                                 # a hard link: do not edit the original
    path.write_text(json.dumps(rows))
    return str(copy), rows


@pytest.fixture(scope='session')
def repo_root():
    return REPO


@pytest.fixture(scope='session')
def synthtown_lyft(tmp_path_factory):
    """SynthTown tiny, seed 0, in the Lyft layout (generated once per test session)."""
    from asyncdepth_plugin.synthetic import generate_dataset
    out = str(tmp_path_factory.mktemp('synthtown') / 'lyft')
    summary = generate_dataset(out, preset='tiny', fmt='lyft', seed=0, progress=False)
    return out, summary


@pytest.fixture(scope='session')
def synthtown_ithaca(tmp_path_factory):
    """SynthTown tiny, seed 0, in the Ithaca365 layout."""
    from asyncdepth_plugin.synthetic import generate_dataset
    out = str(tmp_path_factory.mktemp('synthtown') / 'ithaca365')
    summary = generate_dataset(out, preset='tiny', fmt='ithaca365', seed=0, progress=False)
    return out, summary


@pytest.fixture(scope='session')
def prepared_lyft(synthtown_lyft, tmp_path_factory):
    """tools/create_data.py lyft on SynthTown tiny: (raw root, out dir, summary)."""
    from asyncdepth_plugin.datasets.converters import create_lyft
    out = str(tmp_path_factory.mktemp('prepared') / 'lyft')
    return synthtown_lyft[0], out, create_lyft(synthtown_lyft[0], out, progress=False)


@pytest.fixture(scope='session')
def lyft_test_dataset(prepared_lyft):
    """The test split of the prepared Lyft layout as a dataset without a pipeline."""
    from mmdet3d.registry import DATASETS
    raw, out, _ = prepared_lyft
    return DATASETS.build(dict(type='LyftResplitDataset',
                               data_root=osp.join(raw, 'v1.01-train'),
                               ann_file=osp.join(out, 'lyft_infos_test.pkl'), test_mode=True,
                               pipeline=[]))


@pytest.fixture(scope='session')
def richest_test_sample(lyft_test_dataset):
    """The test sample (no pipeline) of the prepared Lyft layout with the most traversals."""
    ds = lyft_test_dataset
    best = max(range(len(ds)), key=lambda i: len(ds.get_data_info(i)['past_traversals']))
    return ds[best]


@pytest.fixture(scope='session')
def prepared_lyft_past(synthtown_lyft, tmp_path_factory):
    """create_data lyft --history past --min-traversals 0 on SynthTown tiny: every
    keyframe indexed, with the traversals recorded before it (maybe none)."""
    from asyncdepth_plugin.datasets.converters import create_lyft
    out = str(tmp_path_factory.mktemp('prepared') / 'lyft-past')
    return synthtown_lyft[0], out, create_lyft(synthtown_lyft[0], out, progress=False,
                                               history='past', min_traversals=0)


@pytest.fixture(scope='session')
def lyft_map(prepared_lyft_past, tmp_path_factory):
    """The traversal map of SynthTown tiny's test drives (Lyft layout)."""
    import mmengine

    from asyncdepth_plugin.datasets.traversals import build_lyft_map
    raw, out, _ = prepared_lyft_past
    scenes = mmengine.load(osp.join(out, 'lyft_infos_test.pkl'))['metainfo']['scenes']
    map_dir = str(tmp_path_factory.mktemp('map') / 'test')
    build_lyft_map(raw, map_dir, scenes=scenes, progress=False)
    return map_dir


@pytest.fixture(scope='session')
def prepared_ithaca(synthtown_ithaca, tmp_path_factory):
    """tools/create_data.py ithaca365 on SynthTown tiny: (raw root, out dir, summary)."""
    from asyncdepth_plugin.datasets.converters import create_ithaca365
    out = str(tmp_path_factory.mktemp('prepared') / 'ithaca365')
    return synthtown_ithaca[0], out, create_ithaca365(synthtown_ithaca[0], out,
                                                      progress=False)


def _data_root(tmp_path_factory, name, links):
    root = tmp_path_factory.mktemp(name)
    for link, target in links.items():
        os.symlink(target, root / link)
    return str(root) + '/'


@pytest.fixture(scope='session')
def lyft_data_root(prepared_lyft, tmp_path_factory):
    """A ``data_root`` laid out as the SynthTown Lyft configs expect (DATA/synthtown-lyft,
    DATA/synthtown-lyft-resplit), for ``--cfg-options data_root=...``."""
    raw, out, _ = prepared_lyft
    return _data_root(tmp_path_factory, 'data_lyft', {'synthtown-lyft': raw,
                                                      'synthtown-lyft-resplit': out})


@pytest.fixture(scope='session')
def ithaca_data_root(prepared_ithaca, tmp_path_factory):
    """The same for the SynthTown Ithaca365 configs (DATA/synthtown-ithaca365,
    DATA/synthtown-ithaca365-prepared)."""
    raw, out, _ = prepared_ithaca
    return _data_root(tmp_path_factory, 'data_ithaca', {'synthtown-ithaca365': raw,
                                                        'synthtown-ithaca365-prepared': out})


@pytest.fixture(scope='session')
def lyft_db(synthtown_lyft):
    """The Lyft SDK's view of SynthTown tiny (Lyft layout)."""
    from lyft_dataset_sdk.lyftdataset import LyftDataset
    root = osp.join(synthtown_lyft[0], 'v1.01-train')
    return LyftDataset(data_path=root, json_path=osp.join(root, 'v1.01-train'), verbose=False)


def rot_z(a):
    """(3, 3) rotation by ``a`` rad about z."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def cam2ego_of(yaw, t=(1.5, 0.0, 1.6)):
    """(4, 4) pose of a camera (x right, y down, z forward) looking along ego x rotated by
    ``yaw`` about z, at ``t`` (ego: x forward, y left, z up)."""
    cam_axes = np.array([[0, 0, 1], [-1, 0, 0], [0, -1, 0]], dtype=float)
    m = np.eye(4)
    m[:3, :3] = rot_z(yaw) @ cam_axes
    m[:3, 3] = t
    return m


def check_token_chain(rows, first=None, last=None):
    """``prev`` / ``next`` of consecutive table rows link them, end to end; with ``first``
    and ``last``, the chain starts and ends at those tokens."""
    assert rows[0]['prev'] == '' and rows[-1]['next'] == ''
    for a, b in zip(rows, rows[1:]):
        assert a['next'] == b['token'] and b['prev'] == a['token']
    if first is not None:
        assert rows[0]['token'] == first and rows[-1]['token'] == last


def synthtown_dataset_cfg(data_root, split='test', **shorthands):
    """The SynthTown (Lyft layout) FCOS3D + AsyncDepth config's dataset of ``split``, as
    the tools load it with ``shorthands``."""
    from mmengine.registry import init_default_scope

    from asyncdepth_plugin.engine import load_config
    init_default_scope('mmdet3d')
    cfg = load_config(osp.join(REPO, 'configs', 'asyncdepth', 'fcos3d-asyncdepth_r18-scratch_'
                               'fpn_head-gn_1xb4-3000it_synthtown-lyft-mono3d.py'),
                      dict(data_root=data_root, **shorthands))
    return cfg[f'{split}_dataloader'].dataset


# a random model scores every anchor: keep the NMS small so the drive tests stay short
FAST_NMS = ['model.test_cfg.nms_pre=50', 'model.test_cfg.max_per_img=10']


def random_checkpoint(config, path, data_root):
    """A checkpoint of ``config``'s model with seeded random weights, written to ``path``."""
    import copy

    import torch
    from mmdet3d.registry import MODELS
    from mmengine.registry import init_default_scope

    from asyncdepth_plugin.engine import load_config
    cfg = load_config(config, dict(data_root=data_root))
    init_default_scope('mmdet3d')
    torch.manual_seed(0)
    torch.save(dict(state_dict=MODELS.build(copy.deepcopy(cfg.model)).state_dict()), path)
    return path
