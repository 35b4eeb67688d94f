"""Stop a run whose command-line override of a config variable took no effect.

mmengine resolves a config's variables when it reads the file: ``num_traversals = 5`` at
the top of a config is copied into every ``LoadPastTraversals`` step then and there. An
override of the variable alone (mmdet3d's own ``tools/train.py CONFIG --cfg-options
num_traversals=1``) changes the top-level key and nothing that was derived from it, so the
run would silently be the one on disk. The plugin's tools expand such a key (a shorthand,
:data:`~asyncdepth_plugin.engine.SHORTHANDS`) to every path it stands for.

:class:`OverrideCheckHook` is in every plugin config (``configs/_base_/default_runtime.py``,
``default_hooks.override_check``). Before the run it compares each shorthand that is a
top-level variable of the run's config with the config file as written: where the value
was changed (or the key added: a shorthand that is no variable of the file, which nothing
would read) and the components it stands for were not, the run stops before its first
iteration, naming the key, the full paths it stands for and the plugin's tools.
"""
import os.path as osp
from typing import Dict, List, Optional, Tuple

from mmdet3d.registry import HOOKS
from mmengine.config import Config
from mmengine.hooks import Hook

from .config_diff import plain
from .shorthands import SHORTHANDS, expand_shorthands

__all__ = ['OverrideCheckHook', 'dropped_overrides', 'format_dropped']


def _changed_variables(cfg: Config) -> Dict[str, object]:
    """The shorthand keys at the top of ``cfg`` whose value differs from its file's, or
    that its file does not have at all (an override added them: ``test_num_traversals``,
    ``depth_pool``, ...; nothing reads such a key)."""
    filename = getattr(cfg, 'filename', None)
    if not filename or not osp.isfile(filename):
        return {}
    written = Config.fromfile(filename)
    return {k: cfg[k] for k in SHORTHANDS
            if k in cfg and (k not in written or plain(cfg[k]) != plain(written[k]))}


def dropped_overrides(cfg: Config) -> List[Tuple[str, object, Dict[str, object]]]:
    """The overrides of ``cfg`` that changed a top-level variable only.

    Returns:
        list: ``(key, value, {full path: value it needs})`` for each such variable; empty
        when every changed variable was expanded (the plugin's tools) or none changed.
    """
    out = []
    for key, value in _changed_variables(cfg).items():
        try:
            needed = expand_shorthands(cfg, {key: value})
        except (KeyError, ValueError):       # the shorthand has no target in this config
            continue
        needed = {p: v for p, v in needed.items() if p != key}
        if needed:
            out.append((key, value, needed))
    return out


def format_dropped(dropped: List[Tuple[str, object, Dict[str, object]]],
                   config: Optional[str] = None) -> str:
    """The refusal message for :func:`dropped_overrides`'s result."""
    lines = []
    for key, value, needed in dropped:
        paths = ' '.join(f'{p}={v!r}' for p, v in needed.items())
        lines.append(f'--cfg-options {key}={value!r} reached only the top-level key {key!r}: '
                     'mmengine copied the config\'s variables into its components when it '
                     'read the file, and this tool does not expand the plugin\'s shorthands, '
                     f'so the components keep their values. It stands for: {paths}')
    where = config or 'CONFIG'
    lines.append(f'Run the plugin\'s tools, which expand it (python tools/train.py {where} '
                 '--cfg-options KEY=VALUE, or tools/test.py), or give the full paths above.')
    return '\n'.join(lines)


@HOOKS.register_module()
class OverrideCheckHook(Hook):
    """Stop before the run when an override of a config variable did not reach the
    components derived from it (see the module docstring). Training and testing alike."""

    priority = 'VERY_HIGH'

    def before_run(self, runner) -> None:
        dropped = dropped_overrides(runner.cfg)
        if dropped:
            raise RuntimeError('OverrideCheckHook: '
                               + format_dropped(dropped, getattr(runner.cfg, 'filename', None)))
