"""A config as the tools load it: the file, then ``--cfg-options`` merged (options at full
paths, then the shorthands of :mod:`.shorthands` expanded to the paths they stand for).
Every tool and the inferencer load configs with :func:`load_config`.

A shorthand and a full path it stands for given together with different values
(``max_iters=8 train_cfg.max_iters=5``) are refused naming both; the top-level variables
whose copies the options edited follow them (:mod:`.config_variables`), so the dumped
config shows the values that ran.
"""
import copy
import os.path as osp
from typing import Dict, Optional

from mmengine.config import Config

from .config_diff import plain
from .config_variables import follow_edited_copies
from .option_keys import RUNNER_KEYS, check_option_keys, check_option_values, value_at
from .shorthands import expand_shorthands, split_shorthands

__all__ = ['load_config']


def _overlaps(a: str, b: str) -> bool:
    return a == b or a.startswith(b + '.') or b.startswith(a + '.')


def _norm(value):
    value = plain(value)
    if isinstance(value, tuple):
        return [_norm(v) for v in value]
    if isinstance(value, list):
        return [_norm(v) for v in value]
    if isinstance(value, dict):
        return {k: _norm(v) for k, v in value.items() if k != '_delete_'}
    return value


def _check_conflicts(cfg: Config, options: dict, short: dict, expanded: Dict[str, object]):
    """Refuse a full-path option whose value a shorthand given with it changes."""
    touched = [o for o in options if any(_overlaps(o, e) for e in expanded)]
    if not touched:
        return
    after = copy.deepcopy(cfg)
    after.merge_from_dict(expanded, allow_list_keys=True)
    for key in touched:
        given, ran = value_at(cfg, key), value_at(after, key)
        if _norm(given) == _norm(ran):
            continue
        names = [k for k, v in short.items()
                 if any(_overlaps(key, e) for e in expand_shorthands(cfg, {k: v}))]
        by = ' and '.join(f'{k}={short[k]!r}' for k in names or short)
        raise ValueError(f'--cfg-options {by} and {key}={options[key]!r} set {key} to '
                         f'different values ({_norm(ran)!r} and {_norm(given)!r}): give '
                         'one of them')


def load_config(path: str, cfg_options: Optional[dict] = None) -> Config:
    """The config at ``path`` with ``--cfg-options`` merged: options at full paths first,
    then the shorthands, expanded to the full paths they stand for.

    Args:
        path (str): The config file.
        cfg_options (dict, optional): ``--cfg-options`` as mmengine's ``DictAction``
            parses them (full paths and shorthands).

    Raises:
        FileNotFoundError: naming the config.
        KeyError: a key that is neither a key of the config, a key the Runner reads,
            nor a shorthand (with the closest known names), or a shorthand whose target
            the config lacks.
        ValueError: a value that cannot be what the key holds (naming the key), or a
            shorthand and a full path it stands for given with different values.
    """
    if not osp.isfile(path):
        raise FileNotFoundError(f'config file {path!r} not found')
    cfg = Config.fromfile(path)
    written = copy.deepcopy(cfg)
    short, options = split_shorthands(cfg_options)
    check_option_keys(cfg, options)
    check_option_values(cfg, options)
    if options:
        cfg.merge_from_dict(options)
    expanded = expand_shorthands(cfg, short) if short else {}
    if expanded:
        _check_conflicts(cfg, options, short, expanded)
        cfg.merge_from_dict(expanded, allow_list_keys=True)
    if options or expanded:
        follow_edited_copies(written, cfg, list(options) + list(expanded), RUNNER_KEYS)
    return cfg
