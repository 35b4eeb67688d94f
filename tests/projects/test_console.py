"""The study's console: a Runner built through quiet_runner prints nothing while it is built
or trains (its log file holds the config and every logger line), and the progress bar
counts the iterations trained."""
import io
import logging
import os.path as osp

from conftest import SMOKE_R18
from mmengine.config import Config
from mmengine.runner import Runner

from projects.synthtown_study.synthtown_study.console import (
    TrainProgressHook,
    console_warnings_only,
    quiet_runner,
)


def test_a_quiet_runner_trains_with_one_progress_bar(tmp_path, capsys):
    cfg = Config.fromfile(SMOKE_R18)
    cfg.work_dir = str(tmp_path / 'work')
    cfg.train_cfg.max_iters = 3
    cfg.train_cfg.val_interval = 100
    cfg.default_hooks.logger.interval = 1
    runner, log_file = quiet_runner(lambda: Runner.from_cfg(cfg))
    hook = TrainProgressHook('train smoke')
    runner.register_hook(hook)
    seen = []
    real = hook.after_train_iter

    def counting(*args, **kwargs):
        real(*args, **kwargs)
        seen.append(hook.bar.n)
    hook.after_train_iter = counting
    runner.train()
    out, err = capsys.readouterr()
    assert seen == [1, 2, 3]
    assert 'Config:' not in out and 'Epoch' not in out and 'Iter(train)' not in out
    assert 'train smoke' in err and '3/3' in err              # the bar, on stderr
    assert log_file.startswith(cfg.work_dir) and osp.isfile(log_file)
    log = open(log_file).read()
    assert 'Config:' in log and 'Iter(train) [3/3]' in log    # the full log, in the file


def test_a_console_handler_on_a_closed_stream_is_rebound_to_the_console_of_now(capsys):
    """A logger built under an earlier captured console keeps a handler on that (closed)
    stream; rebinding it must not flush the closed stream, and its warnings reach the
    console of now while its INFO lines do not."""
    logger = logging.getLogger('asyncdepth-test-closed-console')
    logger.setLevel(logging.INFO)
    before = io.TextIOWrapper(io.BytesIO())                  # as pytest's capture
    handler = logging.StreamHandler(before)
    logger.addHandler(handler)
    before.close()
    try:
        console_warnings_only(logger)
        logger.info('an info line')
        logger.warning('a warning line')
        out = capsys.readouterr().out
        assert 'a warning line' in out and 'an info line' not in out
        assert handler.level == logging.WARNING
    finally:
        logger.removeHandler(handler)
