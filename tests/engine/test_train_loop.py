"""Resuming by position: the same batches as an uninterrupted run, without loading the
ones already trained on; other samplers fall back to mmengine's advance-by-loading."""
import pytest
import torch
from mmengine.model import BaseModel
from mmengine.runner import Runner
from torch import nn

from asyncdepth_plugin.engine import ResumableSampler


class CountingSet(torch.utils.data.Dataset):
    """Ten samples; counts how many were loaded (on the class: the runner copies the
    dataset)."""

    loaded = 0

    def __len__(self):
        return 10

    def __getitem__(self, i):
        type(self).loaded += 1
        return dict(inputs=torch.tensor([float(i)]), idx=i)


class Recorder(BaseModel):
    """Records the sample indices of every training batch."""

    def __init__(self):
        super().__init__()
        self.fc = nn.Linear(1, 1)
        self.seen = []

    def forward(self, inputs, idx, mode='loss'):
        self.seen.append(idx.tolist())
        return dict(loss=self.fc(inputs).pow(2).mean())


def train(tmp_path, name, max_iters, sampler, resume=False, workers=0):
    CountingSet.loaded = 0
    model = Recorder()
    runner = Runner(
        model=model, work_dir=str(tmp_path / 'work'), experiment_name=name,
        train_dataloader=dict(dataset=CountingSet(), batch_size=3, num_workers=workers,
                              persistent_workers=workers > 0,
                              sampler=dict(type=sampler, shuffle=True, seed=0),
                              collate_fn=dict(type='default_collate')),
        train_cfg=dict(type='ResumableIterBasedTrainLoop', max_iters=max_iters),
        optim_wrapper=dict(optimizer=dict(type='SGD', lr=0.01)),
        default_hooks=dict(checkpoint=dict(type='CheckpointHook', interval=5,
                                           by_epoch=False)),
        default_scope='mmdet3d', resume=resume, randomness=dict(seed=0))
    runner.train()
    return model.seen, CountingSet.loaded


@pytest.mark.parametrize('sampler', ['ResumableSampler', 'DefaultSampler'])
def test_resume_gives_the_uninterrupted_batches(tmp_path, sampler):
    # 10 samples in batches of 3: 4 batches an epoch; iteration 5 is batch 1 of epoch 1
    full, _ = train(tmp_path / 'a', f'full_{sampler}', 7, sampler)
    first, _ = train(tmp_path / 'b', f'first_{sampler}', 5, sampler)
    rest, loaded = train(tmp_path / 'b', f'rest_{sampler}', 7, sampler, resume=True)
    assert first == full[:5] and rest == full[5:]
    assert sorted(sum(full[:4], [])) == list(range(10))          # one epoch: every sample
    # by position only the two batches trained on are loaded; otherwise the 5 skipped too
    assert loaded == (6 if sampler == 'ResumableSampler' else 13 + 6)


def test_sampler_skips_the_next_pass_only():
    s = ResumableSampler(list(range(10)), shuffle=True, seed=3)
    order = list(s)
    s.skip(4)
    assert list(s) == order[4:] and list(s) == order
    s.set_epoch(1)
    assert list(s) != order and sorted(s) == list(range(10))
    with pytest.raises(ValueError, match='skip'):
        s.skip(-1)


def test_resume_by_position_with_persistent_worker_processes(tmp_path):
    """As the SynthTown configs load (one persistent worker), restarted at batch 1 of
    epoch 1."""
    full, _ = train(tmp_path / 'a', 'full_w', 7, 'ResumableSampler', workers=1)
    train(tmp_path / 'b', 'first_w', 5, 'ResumableSampler', workers=1)
    rest, _ = train(tmp_path / 'b', 'rest_w', 7, 'ResumableSampler', resume=True, workers=1)
    assert len(full) == 7 and rest == full[5:]


def test_sampler_indices_carry_their_place_in_the_stream():
    """What the datasets seed a sample's augmentation from: (seed, epoch, rank, position),
    the same after a skip and through the pickling that sends it to a worker."""
    import pickle

    from asyncdepth_plugin.utils.sample_rng import sample_rngs, stream_key
    s = ResumableSampler(list(range(10)), shuffle=True, seed=3)
    s.set_epoch(2)
    full = list(s)
    s.skip(4)
    rest = list(s)
    assert [stream_key(i) for i in full] == [(3, 2, 0, p) for p in range(10)]
    assert [(int(i), stream_key(i)) for i in rest] == [(int(i), stream_key(i))
                                                        for i in full[4:]]
    back = pickle.loads(pickle.dumps(rest[0]))
    assert back == rest[0] and stream_key(back) == stream_key(rest[0])
    # the draws depend on the key only, and the caller's generators are left as they were
    import numpy as np
    np.random.seed(7)
    before = np.random.get_state()[1].copy()
    with sample_rngs(stream_key(full[5])):
        a = np.random.rand(3)
    with sample_rngs(stream_key(rest[1])):
        b = np.random.rand(3)
    with sample_rngs(stream_key(full[6])):
        c = np.random.rand(3)
    assert (a == b).all() and not (a == c).all()
    assert (np.random.get_state()[1] == before).all()
