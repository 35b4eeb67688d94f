"""The study's table of mAP per bucket of earlier drives: each run's gain is over its own
baseline (an AsyncDepth training seed over the baseline of the same seed)."""
import pytest

from projects.synthtown_study.synthtown_study.history_buckets import format_history_buckets


def _by_history(*maps):
    return {b: dict(num_frames=10 * (i + 1), mAP=m) for i, (b, m) in
            enumerate(zip(('0', '1', '3+'), maps))}


def _rows(text):
    return [[c.strip() for c in line.strip('|').split('|')] for line in text.splitlines()]


def test_gain_is_over_the_baseline_of_the_same_seed():
    by_run = {'det@past': _by_history(0.10, 0.20, None),
              'det-asyncdepth@past': _by_history(0.12, 0.25, 0.30),
              'det-seed1@past': _by_history(0.05, 0.20, 0.10),
              'det-asyncdepth-seed1@past': _by_history(0.06, 0.30, 0.20)}
    rows = _rows(format_history_buckets(
        by_run, 'det@past', {'det-asyncdepth-seed1@past': 'det-seed1@past'}))
    head, body = rows[0], rows[2:]
    assert head[:3] == ['earlier drives', 'test frames', 'det@past mAP']
    assert head[4] == 'gain' and head[8] == 'gain over det-seed1@past'
    assert [r[0] for r in body] == ['0', '1', '3+'] and [r[1] for r in body] == ['10', '20', '30']
    # bucket 0: seed-0 AsyncDepth over the seed-0 baseline, seed 1 over seed 1
    assert body[0][3:5] == ['12.0', '+2.0'] and body[0][7:9] == ['6.0', '+1.0']
    assert body[1][7:9] == ['30.0', '+10.0']
    # a bucket without a baseline figure has no gain
    assert body[2][3:5] == ['30.0', 'n/a'] and body[2][7:9] == ['20.0', '+10.0']


def test_default_is_the_first_baseline_and_unknown_runs_are_named():
    by_run = {'b': _by_history(0.10, 0.20, 0.30), 'a': _by_history(0.15, 0.10, 0.30)}
    body = _rows(format_history_buckets(by_run, 'b'))[2:]
    assert [r[4] for r in body] == ['+5.0', '-10.0', '+0.0']
    with pytest.raises(KeyError, match="'c'"):
        format_history_buckets(by_run, 'b', {'a': 'c'})
