"""The check of command-line keys: a ``--cfg-options`` key must name a key of the config
or a shorthand (:data:`~asyncdepth_plugin.engine.SHORTHANDS`); otherwise it is refused,
with the closest known names (a typo would otherwise add an unused top-level key and
change nothing). A value that cannot be what the config holds at its key (a word where
the config has a number or a bool) is refused naming the key
(:func:`check_option_values`)."""
import difflib
import inspect
from typing import Any, Optional

from mmengine.config import Config
from mmengine.runner import Runner

from .shorthands import SHORTHANDS

__all__ = ['check_option_keys', 'check_option_values', 'value_at', 'RUNNER_KEYS',
           'PLUGIN_KEYS']

# the top-level keys mmengine's Runner (and mmdet3d's tools) read from a config, which a
# config need not contain: the Runner's arguments and what it reads with cfg.get
RUNNER_KEYS = frozenset(set(inspect.signature(Runner.__init__).parameters) - {'self', 'cfg'}
                        | {'runner_type', 'find_unused_parameters', 'model_wrapper_cfg',
                           'compile', 'activation_checkpointing', 'efficient_conv_bn_eval',
                           'auto_scale_lr', 'sync_bn'})
# the top-level keys the plugin's hooks read, which a config need not contain
PLUGIN_KEYS = frozenset({'allow_changed_resume', 'allow_partial_checkpoint',
                         'allow_random_init'})


def check_option_keys(cfg: Config, options: Optional[dict]) -> None:
    """Refuse a command-line key whose first part is neither a key of ``cfg``, a shorthand
    nor a key mmengine's Runner reads (:data:`RUNNER_KEYS`): a typo would otherwise add an
    unused top-level key and change nothing.

    Args:
        cfg (Config): The parsed config.
        options (dict, optional): The ``--cfg-options`` (full paths and shorthands).

    Raises:
        KeyError: naming the key and the closest known names.
    """
    known = set(cfg.keys()) | set(SHORTHANDS) | RUNNER_KEYS | PLUGIN_KEYS
    for key in options or {}:
        top = str(key).split('.')[0]
        if top in known:
            continue
        close = difflib.get_close_matches(top, sorted(known), n=3, cutoff=0.6)
        hint = f'; did you mean {" or ".join(repr(c) for c in close)}?' if close else ''
        raise KeyError(f'--cfg-options {key!r}: {top!r} is neither a key of the config, a '
                       f'key the Runner reads, nor a shorthand '
                       f'({", ".join(sorted(SHORTHANDS))}){hint}')


def value_at(cfg: Config, key: str) -> Any:
    """The value at the full path ``key`` (``a.b.0.c``) of ``cfg``; None where there is
    none."""
    top, *rest = str(key).split('.')
    if top not in cfg:
        return None
    node: Any = cfg[top]
    for part in rest:
        if isinstance(node, dict) and part in node:
            node = node[part]
        elif isinstance(node, (list, tuple)) and part.isdigit() and int(part) < len(node):
            node = node[int(part)]
        else:
            return None
    return node


def check_option_values(cfg: Config, options: Optional[dict]) -> None:
    """Refuse a ``--cfg-options`` value that is a word where ``cfg`` holds a number or a
    bool at that key (``train_dataloader.batch_size=abc``): it would fail later, deep in
    the run, without the key.

    Raises:
        ValueError: naming the key, the value and what the config holds there.
    """
    for key, value in (options or {}).items():
        old = value_at(cfg, key)
        if not isinstance(value, str) or old is None:
            continue
        if isinstance(old, bool):
            what = 'True or False'
        elif isinstance(old, (int, float)):
            what = 'a number'
        else:
            continue
        raise ValueError(f'--cfg-options {key}={value!r}: the config holds {old!r} there, '
                         f'so the value must be {what}, not {value!r}')
