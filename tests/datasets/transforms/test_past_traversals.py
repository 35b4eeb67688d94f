"""LoadPastTraversals and PastTraversalNoise on SynthTown tiny, through the dataset; a
missing store frame names the sample."""

import numpy as np
import pytest
from conftest import synthtown_dataset_cfg
from mmdet3d.registry import DATASETS, TRANSFORMS

from asyncdepth_plugin.datasets.traversals.store import StoreError, read_frame


@pytest.fixture(scope='module')
def sample(richest_test_sample):
    return richest_test_sample


def load(results, **kw):
    return TRANSFORMS.build(dict(type='LoadPastTraversals', **kw))(dict(results))


def test_points_come_to_the_current_lidar_frame(sample):
    out = load(sample, num_traversals=5)
    n = len(sample['past_traversals'])
    assert 2 <= n < 5
    assert out['past_mask'].tolist() == [True] * n + [False] * (5 - n)
    assert all(len(p) == 0 for p in out['past_points'][n:])
    cur = np.asarray(sample['lidar2global'])
    parts = []
    for tok in sample['past_traversals'][0]['frames']:
        pts, l2g = read_frame(sample['traversal_store'], tok)
        m = np.linalg.inv(cur) @ l2g
        parts.append(pts @ m[:3, :3].T + m[:3, 3])
    np.testing.assert_allclose(out['past_points'][0], np.concatenate(parts), atol=1e-4)
    # the past drive passed within 3 m: its points surround the current LiDAR
    centre = np.median(out['past_points'][0][:, :2], axis=0)
    assert np.linalg.norm(centre) < 25.0


def test_the_frame_cache_changes_nothing_but_the_decoding(sample):
    t = TRANSFORMS.build(dict(type='LoadPastTraversals', num_traversals=5))
    first = t(dict(sample))
    frames = sum(len(tr['frames']) for tr in sample['past_traversals'])
    assert (t.cache.hits, t.cache.misses) == (0, frames)
    again = t(dict(sample))                     # another camera of the same frame
    assert (t.cache.hits, t.cache.misses) == (frames, frames)
    uncached = load(sample, num_traversals=5, cache_mb=0)
    for a, b, c in zip(first['past_points'], again['past_points'], uncached['past_points']):
        assert np.array_equal(a, b) and np.array_equal(a, c)
        assert a.flags.writeable                # the moved copies, not the cached arrays


def test_first_is_deterministic_random_draws_from_the_best(sample):
    a, b = load(sample, num_traversals=2), load(sample, num_traversals=2)
    assert all(np.array_equal(x, y) for x, y in zip(a['past_points'], b['past_points']))
    np.random.seed(0)
    sizes = {len(load(sample, num_traversals=1, select='random')['past_points'][0])
             for _ in range(20)}
    assert len(sizes) > 1                       # different traversals drawn
    best = load(sample, num_traversals=1)['past_points'][0]
    for _ in range(5):
        got = load(sample, num_traversals=1, select='random', top_k=1)['past_points'][0]
        assert np.array_equal(got, best)


def test_repeat_fill_and_zero_traversals(sample):
    out = load(sample, num_traversals=5, fill='repeat')
    n = len(sample['past_traversals'])
    assert out['past_mask'].all()
    assert np.array_equal(out['past_points'][n], out['past_points'][0])
    empty = dict(sample, past_traversals=[])
    for fill in ('mask', 'repeat'):
        out = load(empty, num_traversals=3, fill=fill)
        assert out['past_mask'].tolist() == [False] * 3
        assert all(p.shape == (0, 3) for p in out['past_points'])


def test_noise_translation_and_yaw(sample):
    base = load(sample, num_traversals=2)
    zero = TRANSFORMS.build(dict(type='PastTraversalNoise'))(dict(base))
    assert all(np.array_equal(a, b) for a, b in zip(zero['past_points'], base['past_points']))
    shift = TRANSFORMS.build(dict(type='PastTraversalNoise', sigma_t=0.2, seed=1))
    a, b = shift(dict(base)), shift(dict(base))
    assert np.array_equal(a['past_points'][0], b['past_points'][0])     # seeded per sample
    d = a['past_points'][0] - base['past_points'][0]
    np.testing.assert_allclose(d, np.broadcast_to(d[0], d.shape), atol=1e-4)  # one shift
    np.testing.assert_allclose(d[0], a['past_noise']['translation'], atol=1e-4)
    other = shift(dict(base, sample_idx=base['sample_idx'] + 1))
    assert not np.allclose(other['past_noise']['translation'], a['past_noise']['translation'])
    rot = TRANSFORMS.build(dict(type='PastTraversalNoise', sigma_r=1.0, seed=2))(dict(base))
    p, q = base['past_points'][1], rot['past_points'][1]
    np.testing.assert_allclose(np.linalg.norm(q[:, :2], axis=1),
                               np.linalg.norm(p[:, :2], axis=1), rtol=1e-4, atol=1e-3)
    np.testing.assert_allclose(q[:, 2], p[:, 2], atol=1e-5)
    assert rot['past_noise']['yaw'] != 0.0
    with pytest.raises(ValueError, match='sigma'):
        TRANSFORMS.build(dict(type='PastTraversalNoise', sigma_t=-1))


def test_a_missing_store_frame_names_the_sample(tmp_path):
    load = TRANSFORMS.build(dict(type='LoadPastTraversals', num_traversals=1))
    results = dict(sample_idx=3, token='frame-3', cam_name='CAM_FRONT',
                   traversal_store=str(tmp_path), lidar2global=np.eye(4),
                   past_traversals=[dict(scene='drive-2', frames=['ab' + '0' * 30])])
    with pytest.raises(StoreError, match=r'sample 3 \(frame-3, CAM_FRONT\), past traversal '
                                         r'of scene drive-2: past frame ab0+ is not in'):
        load(results)



@pytest.mark.parametrize('knob', ['past_noise', 'train_past_noise'])
def test_a_negative_noise_seed_names_the_key_when_the_dataset_is_built(knob, lyft_data_root):
    split = 'train' if knob.startswith('train') else 'test'
    cfg = synthtown_dataset_cfg(lyft_data_root, split,
                                 **{knob: dict(sigma_t=0.5, sigma_r=1.0, seed=-1)})
    with pytest.raises(ValueError, match=r'PastTraversalNoise seed must be None or an integer '
                                         r'>= 0, got -1 \(the knobs past_noise\.seed / '
                                         r'train_past_noise\.seed'):
        DATASETS.build(cfg)
