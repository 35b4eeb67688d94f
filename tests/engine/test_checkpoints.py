"""Checkpoints that survive a kill: written then renamed, ``last_checkpoint`` updated after,
old ones deleted last; ``--resume`` skips incomplete or corrupt files and says so.

The runs use the plugin's iteration-based schedule (configs/_base_/schedules/adamw_iters.py,
on the default runtime) with a toy model, through tools/train.py's entry point."""
import glob
import os
import os.path as osp
import re
import signal
import textwrap

import pytest
import torch
from conftest import REPO, run_python

from asyncdepth_plugin.compat import load_trusted_local_checkpoint
from asyncdepth_plugin.engine import checkpoint_problem, find_resumable_checkpoint

SCHEDULE = osp.join(REPO, 'configs', '_base_', 'schedules', 'adamw_iters.py')

# tools/train.py with a toy model and data registered; KILL_DURING=iter_N.pth kills the
# process (SIGKILL, or the signal KILL_WITH names) half-way through writing that checkpoint,
# wherever it is written.
TRAIN = textwrap.dedent('''
    import os, os.path as osp, signal, sys
    import torch
    from mmdet3d.registry import DATASETS, MODELS
    from mmengine.fileio.backends import LocalBackend
    from mmengine.model import BaseModel

    @MODELS.register_module()
    class ToyRegressor(BaseModel):
        def __init__(self):
            super().__init__()
            self.fc = torch.nn.Linear(256, 256)
        def forward(self, inputs, mode='loss', **kwargs):
            return dict(loss=self.fc(inputs).pow(2).mean())

    @DATASETS.register_module()
    class ToySet(torch.utils.data.Dataset):
        metainfo = dict(classes=('toy', ))
        def __len__(self):
            return 6
        def __getitem__(self, i):
            return dict(inputs=torch.linspace(-1, 1, 256) * (i + 1))

    kill = os.environ.get('KILL_DURING')
    if kill:
        put = LocalBackend.put
        def put_then_die(self, obj, filepath):
            if kill in osp.basename(str(filepath)):
                with open(filepath, 'wb') as f:
                    f.write(obj[:len(obj) // 2])
                    f.flush()
                    os.fsync(f.fileno())
                os.kill(os.getpid(), getattr(signal, 'SIG' + os.environ.get('KILL_WITH', 'KILL')))
            return put(self, obj, filepath)
        LocalBackend.put = put_then_die

    from asyncdepth_plugin.engine import train_main
    train_main(sys.argv[1:])
''')


def _config(tmp_path, max_keep):
    path = tmp_path / 'toy.py'
    path.write_text(textwrap.dedent(f'''
        _base_ = [{SCHEDULE!r}]
        model = dict(type='ToyRegressor')
        train_dataloader = dict(batch_size=2, num_workers=0, dataset=dict(type='ToySet'),
                                sampler=dict(type='ResumableSampler', shuffle=True),
                                collate_fn=dict(type='default_collate'))
        train_cfg = dict(max_iters=4, val_interval=4)
        val_cfg = None
        test_cfg = None
        default_hooks = dict(logger=dict(interval=1),
                             checkpoint=dict(interval=1, max_keep_ckpts={max_keep}))
    '''))
    script = tmp_path / 'train.py'
    script.write_text(TRAIN)
    return str(script), str(path)


def _train(script, config, work, *extra, kill=None, check=True, kill_with='KILL'):
    env = {'PYTHONPATH': REPO, 'OMP_NUM_THREADS': '1', 'KILL_WITH': kill_with}
    if kill:
        env['KILL_DURING'] = kill
    return run_python([script, config, '--work-dir', str(work), *extra], timeout=300,
                      env=env, check=check)


def _ckpts(work):
    return sorted(osp.basename(p) for p in glob.glob(osp.join(str(work), '*.pth')))


def _iter_of(path):
    return load_trusted_local_checkpoint(path, map_location='cpu')['meta']['iter']


@pytest.mark.parametrize('max_keep', [1, 2])
def test_a_kill_while_a_checkpoint_is_written_keeps_the_last_complete_one(tmp_path,
                                                                           max_keep):
    script, config = _config(tmp_path, max_keep)
    work = tmp_path / 'work'
    proc = _train(script, config, work, kill='iter_3.pth', check=False)
    assert proc.returncode == -signal.SIGKILL, proc.stderr[-3000:]
    # no partial file under a checkpoint's name; the older ones are still there
    assert _ckpts(work) == ['iter_1.pth', 'iter_2.pth'][-max_keep:]
    for name in _ckpts(work):
        assert checkpoint_problem(str(work / name)) is None, name
    named = (work / 'last_checkpoint').read_text().strip()
    assert named == str(work / 'iter_2.pth') and checkpoint_problem(named) is None
    # the interrupted write is a dot-file temporary, removed when training starts again
    assert glob.glob(osp.join(str(work), '.iter_3.pth.*.tmp'))

    proc = _train(script, config, work, '--resume')
    assert re.search(r'resumed epoch: \d+, iter: 2', proc.stdout + proc.stderr)
    assert _ckpts(work) == ['iter_3.pth', 'iter_4.pth'][-max_keep:]
    assert not glob.glob(osp.join(str(work), '.*.tmp'))
    assert _iter_of(str(work / 'iter_4.pth')) == 4
    assert (work / 'last_checkpoint').read_text().strip() == str(work / 'iter_4.pth')


def test_sigterm_while_a_checkpoint_is_written_leaves_nothing_partial(tmp_path):
    """SIGTERM (a scheduler's stop) half-way through iter_3.pth: the run ends with exit
    code 143, the temporary is removed at once, iter_2.pth and last_checkpoint stand."""
    script, config = _config(tmp_path, 2)
    work = tmp_path / 'work'
    proc = _train(script, config, work, kill='iter_3.pth', check=False, kill_with='TERM')
    assert proc.returncode == 128 + signal.SIGTERM, proc.stderr[-3000:]
    assert not [p for p in os.listdir(work) if p.endswith('.tmp')], os.listdir(work)
    assert _ckpts(work) == ['iter_1.pth', 'iter_2.pth']
    assert (work / 'last_checkpoint').read_text().strip() == str(work / 'iter_2.pth')
    assert checkpoint_problem(str(work / 'iter_2.pth')) is None


def _truncate(path):
    size = osp.getsize(path)
    with open(path, 'r+b') as f:
        f.truncate(size // 2)


@pytest.mark.parametrize('how', ['auto', 'explicit'])
def test_resume_skips_an_incomplete_checkpoint_and_says_so(tmp_path, how):
    """A partial iter_3.pth (as mmengine's own hook leaves after a kill) that
    last_checkpoint names, or that is given to --resume: the run resumes from iter_2.pth,
    with a warning naming the skipped file."""
    script, config = _config(tmp_path, -1)
    work = tmp_path / 'work'
    _train(script, config, work, '--cfg-options', 'max_iters=3')
    _truncate(str(work / 'iter_3.pth'))
    resume = ['--resume'] if how == 'auto' else ['--resume', str(work / 'iter_3.pth')]
    proc = _train(script, config, work, *resume)
    out = proc.stdout + proc.stderr
    assert re.search(r'Not resuming from checkpoint \S*iter_3\.pth: incomplete', out), out
    assert re.search(r'resumed epoch: \d+, iter: 2', out)
    assert _iter_of(str(work / 'iter_4.pth')) == 4
    assert checkpoint_problem(str(work / 'iter_3.pth')) is None       # written again


def test_checkpoint_problem_names_truncation_and_bit_flips(tmp_path):
    good = str(tmp_path / 'iter_1.pth')
    torch.save(dict(state_dict=dict(w=torch.arange(200000, dtype=torch.float32))), good)
    assert checkpoint_problem(good) is None
    data = open(good, 'rb').read()
    cut = tmp_path / 'iter_2.pth'
    cut.write_bytes(data[:len(data) // 2])
    assert checkpoint_problem(str(cut)).startswith('incomplete: cut short')
    flipped = bytearray(data)
    flipped[len(data) // 2] ^= 0x10                      # inside the tensor's bytes
    (tmp_path / 'iter_3.pth').write_bytes(bytes(flipped))
    assert 'fails its checksum' in checkpoint_problem(str(tmp_path / 'iter_3.pth'))
    (tmp_path / 'iter_4.pth').write_bytes(b'')
    assert checkpoint_problem(str(tmp_path / 'iter_4.pth')) == 'empty (0 bytes)'
    # the newest complete one is found; last_checkpoint naming a broken one is skipped
    (tmp_path / 'last_checkpoint').write_text(str(tmp_path / 'iter_3.pth'))
    seen = []
    assert find_resumable_checkpoint(str(tmp_path), warn=seen.append) == good
    assert [m.split(':')[0] for m in seen] == [
        f'Not resuming from checkpoint {tmp_path}/iter_{i}.pth' for i in (4, 3, 2)] + [
        f'Resuming from {good}; last_checkpoint names {tmp_path}/iter_3.pth'.split(':')[0]]
    # explicit: an older complete one in the same folder, else an error naming the file
    assert find_resumable_checkpoint(str(tmp_path), str(tmp_path / 'iter_3.pth'),
                                     warn=seen.append) == good
    os.remove(good)
    with pytest.raises(RuntimeError, match=r'iter_3\.pth cannot be resumed from \(corrupt'):
        find_resumable_checkpoint(str(tmp_path), str(tmp_path / 'iter_3.pth'),
                                  warn=seen.append)
    # nothing complete: training starts from 0, after a warning
    seen.clear()
    assert find_resumable_checkpoint(str(tmp_path), warn=seen.append) is None
    assert 'training starts from iteration 0' in seen[-1]


def _toy_runner(tmp_path, work, options, resume=False):
    """A Runner of the toy model (registered by :data:`TRAIN`'s classes, in process) on
    a 2-iteration cosine schedule, loaded as the tools load it with ``options``."""
    from mmengine.runner import Runner

    from asyncdepth_plugin.engine import load_config
    from asyncdepth_plugin.engine.checkpoints import find_resumable_checkpoint as find
    exec(compile(TRAIN.split('kill = ')[0].replace('@MODELS.register_module()',
                                                   '@MODELS.register_module(force=True)')
                 .replace('@DATASETS.register_module()',
                          '@DATASETS.register_module(force=True)'), 'toy', 'exec'), {})
    path = tmp_path / 'cosine.py'
    path.write_text(textwrap.dedent(f'''
        _base_ = [{SCHEDULE!r}]
        model = dict(type='ToyRegressor')
        train_dataloader = dict(batch_size=2, num_workers=0, dataset=dict(type='ToySet'),
                                sampler=dict(type='ResumableSampler', shuffle=True),
                                collate_fn=dict(type='default_collate'))
        max_iters = 2
        train_cfg = dict(max_iters=max_iters, val_interval=max_iters)
        param_scheduler = [dict(type='CosineAnnealingLR', by_epoch=False, begin=0,
                                end=max_iters, T_max=max_iters, eta_min=1e-5)]
        val_cfg = None
        test_cfg = None
        default_hooks = dict(logger=dict(interval=1), checkpoint=dict(interval=1))
    '''))
    cfg = load_config(str(path), options)
    cfg.work_dir = str(work)
    cfg.resume = resume
    cfg.load_from = find(str(work)) if resume else None
    return Runner.from_cfg(cfg)


def test_resume_refuses_changed_settings_naming_them_or_logs_what_no_longer_replays(
        tmp_path):
    """The issue's case: batch size 2 -> 1 and max_iters 2 -> 4 (the cosine's end moves)
    after a 2-iteration run: refused naming both, or with allow_changed_resume=True
    resumed with a warning saying what no longer replays."""
    from asyncdepth_plugin.engine.resume_check import ChangedResumeError
    work = tmp_path / 'work'
    _toy_runner(tmp_path, work, None).train()
    recorded = load_trusted_local_checkpoint(str(work / 'iter_2.pth'),
                                             map_location='cpu')['meta']['run_settings']
    assert recorded['batch_size'] == 2 and recorded['dataset_length'] == 6
    changed = {'max_iters': 4, 'train_dataloader.batch_size': 1}
    runner = _toy_runner(tmp_path, work, changed, resume=True)
    with pytest.raises(ChangedResumeError) as err:
        runner.train()
    msg = str(err.value)
    assert 'iter_2.pth' in msg and 'batch_size: 2 -> 1' in msg
    assert 'param_scheduler.0.end: 2 -> 4' in msg and 'T_max: 2 -> 4' in msg
    assert 'allow_changed_resume=True' in msg
    assert runner.iter == 0                                  # nothing was restored
    # the same settings resume without a word; changed ones with the option, logged
    runner = _toy_runner(tmp_path, work, dict(max_iters=2), resume=True)
    runner.train()
    assert runner.iter == 2
    runner = _toy_runner(tmp_path, work, dict(changed, allow_changed_resume=True),
                         resume=True)
    runner.train()
    assert runner.iter == 4
    log = ''.join(open(p).read() for p in glob.glob(str(work / '*' / '*.log')))
    assert re.search(r'Resuming \S*iter_2\.pth with changed settings .*what no longer '
                     r'replays:\n\s+batch_size: 2 -> 1 \(the batches after the checkpoint', log)
