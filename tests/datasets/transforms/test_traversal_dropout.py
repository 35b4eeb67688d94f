"""Traversal dropout of LoadPastTraversals: the share of samples without any traversal and
the counts of the others follow the option, and the draws depend only on the sample's
place in the sampler's stream (what exact resume restores)."""
import os.path as osp
from collections import Counter

import numpy as np
import pytest
from mmdet3d.registry import DATASETS, TRANSFORMS
from mmengine.registry import init_default_scope

from asyncdepth_plugin.utils.sample_rng import StreamIndex


@pytest.fixture(scope='module')
def sample(richest_test_sample):
    return richest_test_sample


def _counts(sample, draws, **kw):
    t = TRANSFORMS.build(dict(type='LoadPastTraversals', select='random', **kw))
    np.random.seed(0)
    return [int(t(dict(sample))['past_mask'].sum()) for _ in range(draws)]


def test_counts_follow_the_dropout_share_and_the_uniform_count(sample):
    avail = len(sample['past_traversals'])
    assert avail >= 2
    n = avail + 2                               # more slots than the sample has
    counts = Counter(_counts(sample, 600, num_traversals=n, traversal_dropout=0.25))
    # no traversal: the dropout share (600 draws: 3 sigma is about 0.05)
    assert abs(counts[0] / 600 - 0.25) < 0.06, counts
    # the others: k uniform in 1..n, capped by the available traversals
    assert set(counts) <= set(range(avail + 1))
    rest = 600 - counts[0]
    for k in range(1, avail):
        assert abs(counts[k] / rest - 1 / n) < 0.07, (k, counts)
    assert abs(counts[avail] / rest - (n - avail + 1) / n) < 0.08, counts


def test_without_dropout_every_sample_gets_all_it_has(sample):
    avail = len(sample['past_traversals'])
    assert set(_counts(sample, 20, num_traversals=5)) == {min(5, avail)}


def test_the_slots_stay_num_traversals_and_dropped_ones_are_masked(sample):
    t = TRANSFORMS.build(dict(type='LoadPastTraversals', select='random', num_traversals=3,
                              traversal_dropout=0.5))
    np.random.seed(1)
    outs = [t(dict(sample)) for _ in range(30)]
    assert all(len(o['past_points']) == 3 and len(o['past_mask']) == 3 for o in outs)
    dropped = [o for o in outs if not o['past_mask'].any()]
    assert dropped and all(sum(len(p) for p in o['past_points']) == 0 for o in dropped)


@pytest.mark.parametrize('kw, match', [
    (dict(traversal_dropout=1.0), r'\[0, 1\)'),
    (dict(traversal_dropout=-0.1), r'\[0, 1\)'),
    (dict(traversal_dropout='a lot'), 'a number'),
    (dict(traversal_dropout=0.2, select='first'), "select='random'"),
    (dict(top_k=0), 'top_k'),
])
def test_bad_options_are_refused(kw, match):
    kw.setdefault('select', 'random')
    with pytest.raises(ValueError, match=match):
        TRANSFORMS.build(dict(type='LoadPastTraversals', **kw))


def test_the_draws_depend_only_on_the_stream_position(prepared_lyft):
    """What a resume restores is the stream key of each index; the dataset seeds the
    pipeline from it, so the dropout draws replay in any order and in a fresh process."""
    raw, out, _ = prepared_lyft
    init_default_scope('mmdet3d')
    ds = DATASETS.build(dict(
        type='LyftResplitDataset', data_root=osp.join(raw, 'v1.01-train'),
        ann_file=osp.join(out, 'lyft_infos_train.pkl'), filter_empty_gt=False,
        pipeline=[dict(type='LoadPastTraversals', select='random', num_traversals=4,
                       traversal_dropout=0.4, cache_mb=0)]))
    keys = [StreamIndex(i % len(ds), (7, 0, 0, i)) for i in range(24)]

    def masks(order):
        return {int(k.key[3]): tuple(ds[k]['past_mask'].tolist()) for k in order}

    forward, backward = masks(keys), masks(keys[::-1])
    assert forward == backward
    counts = [sum(m) for m in forward.values()]
    assert 0 in counts and max(counts) > 0      # both kinds of sample were drawn
    # another position of the same index draws anew
    other = masks([StreamIndex(int(k), (7, 1, 0, k.key[3])) for k in keys])
    assert other != forward
