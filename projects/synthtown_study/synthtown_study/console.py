"""What the study prints on the console: its stages, one progress bar per training (with
its ETA) and the tables. The Runner's full log (config, environment, every logger line)
goes to its work dir's log file only; warnings and errors still reach the console.
"""
import contextlib
import io
import logging
import os.path as osp
import sys
import warnings
from typing import Callable, Iterator, Optional

from mmengine.hooks import Hook
from mmengine.logging import MMLogger
from tqdm import tqdm

__all__ = ['say', 'quiet_runner', 'console_warnings_only', 'quiet_python_warnings',
           'TrainProgressHook']


def say(message: str) -> None:
    """One line of the study's own output."""
    print(f'[study] {message}', flush=True)


def _not_a_deprecation_notice(record: logging.LogRecord) -> bool:
    return 'deprecated' not in record.getMessage()


def console_warnings_only(logger: logging.Logger) -> None:
    """Console handlers of ``logger`` show warnings and errors only, without the stack's
    deprecation notices (its log file keeps everything); they write to the console of now
    (``sys.stdout``), also when the stream they had is closed (a captured console of
    before)."""
    for handler in logger.handlers:
        if type(handler) is logging.StreamHandler:          # not a FileHandler
            if getattr(handler.stream, 'closed', False):
                handler.stream = sys.stdout                   # setStream would flush it
            else:
                handler.setStream(sys.stdout)
            handler.setLevel(logging.WARNING)
            if _not_a_deprecation_notice not in handler.filters:
                handler.addFilter(_not_a_deprecation_notice)


def quiet_python_warnings() -> None:
    """Hide the Python warnings of the pinned stack that say nothing about the run
    (setuptools' pkg_resources notice, torch's meshgrid indexing notice)."""
    warnings.filterwarnings('ignore', message='pkg_resources is deprecated')
    warnings.filterwarnings('ignore', message='torch.meshgrid: in an upcoming release')


@contextlib.contextmanager
def _swallow_stdout() -> Iterator[None]:
    real = sys.stdout
    sys.stdout = io.StringIO()
    try:
        yield
    finally:
        sys.stdout = real


def quiet_runner(build: Callable[[], object]):
    """``build()`` (a Runner) with its console output kept out of the console: what the
    Runner logs while it is built (the environment, the whole config) goes to its log file
    only, and so does every later INFO line; returns the runner and its log file."""
    console_warnings_only(MMLogger.get_instance('mmengine'))
    with _swallow_stdout():
        runner = build()
    console_warnings_only(runner.logger)
    log_file = osp.join(runner.log_dir, f'{runner.timestamp}.log')
    return runner, log_file


class TrainProgressHook(Hook):
    """A progress bar over the training iterations (from the resumed one), with its ETA
    and the running loss."""

    priority = 'VERY_LOW'

    def __init__(self, desc: str) -> None:
        self.desc = desc
        self.bar: Optional[tqdm] = None

    def before_train(self, runner) -> None:
        self.bar = tqdm(total=runner.max_iters, initial=runner.iter, desc=self.desc,
                        unit='it', dynamic_ncols=True)

    def after_train_iter(self, runner, batch_idx: int, data_batch=None,
                         outputs=None) -> None:
        if self.bar is None:
            return
        self.bar.update(1)
        loss = (outputs or {}).get('loss')
        if loss is not None:
            loss = loss.detach() if hasattr(loss, 'detach') else loss
            self.bar.set_postfix(loss=f'{float(loss):.3f}', refresh=False)

    def after_train(self, runner) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None
