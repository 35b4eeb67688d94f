"""history='past': no chosen traversal frame is later than its sample, on a world whose
drives interleave in time; and the converter records the times and the counts."""
import os.path as osp

import mmengine
import numpy as np
import pytest

from asyncdepth_plugin.datasets.traversals import (
    TraversalFrame,
    build_traversal_index,
    later_than_sample,
)


def interleaved_world(num_drives=6, frames=60, spacing=1.0, seed=0):
    """Drives along the same straight road, overlapping in time: drive k starts at
    ``50 k`` s and takes one frame a second, so drive k+1 starts while drive k still runs,
    and a sample's neighbours are partly earlier, partly later."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(num_drives):
        for i in range(frames):
            xy = np.array([i * spacing + rng.uniform(-0.3, 0.3), rng.uniform(-0.5, 0.5)])
            out.append(TraversalFrame(token=f'd{k}f{i:03d}', scene=f'drive{k}', order=i,
                                      xy=xy, split='test', timestamp=50.0 * k + i))
    return out


def test_past_never_chooses_a_later_frame_and_any_does():
    frames = interleaved_world()
    by_token = {f.token: f for f in frames}
    kw = dict(offsets=(0, -20, 20), min_traversals=0)
    past, _ = build_traversal_index(frames, history='past', **kw)
    anyh, _ = build_traversal_index(frames, history='any', **kw)
    checked = 0
    for tok, travs in past.items():
        t = by_token[tok].timestamp
        for trav in travs:
            assert len(trav['timestamps']) == 3
            for ftok, ts in zip(trav['frames'], trav['timestamps']):
                assert by_token[ftok].timestamp == ts < t
                checked += 1
    assert checked > 100
    # the protocol difference is real on this world: 'any' uses later drives
    later = [tok for tok, travs in anyh.items()
             if later_than_sample(travs, by_token[tok].timestamp)]
    assert len(later) > len(anyh) // 4
    # the earliest drive has no past at all
    assert all(not past.get(f'd0f{i:03d}') for i in range(60))


def test_a_drive_running_past_the_sample_offers_only_its_earlier_frames():
    # drive k passes x at t = 50 k + x: a drive2 sample at x = 30 (t = 130) has drive0
    # (t <= 59) and drive1 (t <= 109) behind it, drive3 (t >= 150) not yet; a drive2
    # sample at x = 45 (t = 145) still has no drive3 frame
    frames = interleaved_world(num_drives=4)
    past, _ = build_traversal_index(frames, history='past', offsets=(0, -20, 20),
                                    min_traversals=0)
    assert {t['scene'] for t in past['d2f030']} == {'drive0', 'drive1'}
    assert 'drive3' not in {t['scene'] for t in past['d2f045']}


def test_past_needs_timestamps_and_a_known_history():
    frames = [TraversalFrame(token='a', scene='s', order=0, xy=np.zeros(2), split='test')]
    with pytest.raises(ValueError, match='timestamp'):
        build_traversal_index(frames, offsets=(0,), history='past')
    with pytest.raises(ValueError, match='history'):
        build_traversal_index(frames, offsets=(0,), history='future')


def test_converter_records_times_and_counts_the_samples_past_loses(prepared_lyft_past):
    _, out, summary = prepared_lyft_past
    h = summary['history']
    assert h['built_with'] == 'past'
    for split in ('train', 'test'):
        info = mmengine.load(osp.join(out, f'lyft_infos_{split}.pkl'))
        assert info['metainfo']['history'] == 'past'
        n_empty = 0
        for f in info['data_list']:
            n_empty += not f['past_traversals']
            for t in f['past_traversals']:
                assert len(t['timestamps']) == len(t['frames'])
                assert max(t['timestamps']) < f['timestamp']
        s = h[split]
        assert s['with_later_drive_under_any'] <= s['samples_under_any']
        assert s['lose_traversals_under_past'] >= s['dropped_under_past']
        # with min_traversals 0 every sample without a past is still indexed (empty)
        assert s['samples_under_past'] == len(info['data_list'])
    assert h['test']['with_later_drive_under_any'] > 0
