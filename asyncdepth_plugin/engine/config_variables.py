"""A config's top-level variables kept equal to the components that run.

mmengine copies a config's variables into its components when it reads the file: the
top-level ``train_pipeline`` (or ``past_train``, a piece of it) is copied into
``train_dataloader.dataset.pipeline``. An override of the component (a full path, or a
shorthand expanded to full paths) changes the copy only, so the dumped config would show
the old variable beside the new component. :func:`follow_edited_copies` sets each such
variable to its edited copy, so the dumped config shows the values that ran.

A variable follows its copies only where the link is certain: every copy of it in the
run's components (the keys the Runner reads) is found by equality in the config as
written (the whole value, or for a list a run of consecutive items), the edits were made
inside the copies (not replacing a copy whole, e.g. another featurizer type), every copy
ends up the same, and the variable itself was not overridden. Otherwise it is left as
written.
"""
from typing import Any, Iterable, Iterator, List, Optional, Sequence, Tuple

from mmengine.config import Config

from .config_diff import plain

__all__ = ['follow_edited_copies']

Path = Tuple[str, ...]


def _walk(node: Any, path: Path = ()) -> Iterator[Tuple[Path, Any]]:
    yield path, node
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _walk(v, path + (str(k), ))
    elif isinstance(node, (list, tuple)):
        for i, v in enumerate(node):
            yield from _walk(v, path + (str(i), ))


def _at(node: Any, path: Path) -> Tuple[bool, Any]:
    for part in path:
        if isinstance(node, dict) and part in node:
            node = node[part]
        elif isinstance(node, (list, tuple)) and part.isdigit() and int(part) < len(node):
            node = node[int(part)]
        else:
            return False, None
    return True, node


def _copies(value: Any, tree: dict, roots: Iterable[str]) -> List[Tuple[Path, Optional[slice]]]:
    """Where ``value`` (a list or dict) is in ``tree[root]``: the path of each equal node,
    and for a list also each run of equal consecutive items (path of the list, slice)."""
    out = []
    for root in roots:
        for path, node in _walk(tree[root], (root, )):
            if node == value:
                out.append((path, None))
            elif (isinstance(value, list) and isinstance(node, list)
                  and 0 < len(value) < len(node)):
                n = len(value)
                out += [(path, slice(i, i + n)) for i in range(len(node) - n + 1)
                        if node[i:i + n] == value]
    return out


def _below(edited: Path, path: Path, where: Optional[slice]) -> Optional[str]:
    """'inside' when the edit at ``edited`` is inside the copy at ``path`` (``where``: the
    copy's items of that list), 'over' when it replaces the copy (or what holds it),
    else None."""
    if len(edited) <= len(path):
        return 'over' if path[:len(edited)] == edited else None
    if edited[:len(path)] != path:
        return None
    if where is None:
        return 'inside'
    item = edited[len(path)]
    return 'inside' if item.isdigit() and where.start <= int(item) < where.stop else None


def follow_edited_copies(written: Config, cfg: Config, edited: Sequence[str],
                         components: Iterable[str]) -> List[str]:
    """Set each top-level variable of ``cfg`` to its copies where those were edited.

    Args:
        written (Config): The config as parsed from its file (no override).
        cfg (Config): The same with the overrides merged; changed in place.
        edited (Sequence[str]): The full paths the overrides set (``a.b.0.c``).
        components (Iterable[str]): The top-level keys that run (the Runner's); the
            others are variables.

    Returns:
        list: The variables that were set.
    """
    before, after = plain(written.to_dict()), plain(cfg.to_dict())
    roots = [k for k in components if k in before and k in after]
    edits = [tuple(str(e).split('.')) for e in edited]
    changed = []
    for name, value in before.items():
        if name in roots or not isinstance(value, (list, dict)) or not value:
            continue
        if name not in after or after[name] != value:
            continue                         # overridden itself, or removed
        copies = _copies(value, before, roots)
        relations = [[_below(e, p, s) for e in edits] for p, s in copies]
        if not copies or any('over' in r for r in relations) or \
                not any('inside' in r for r in relations):
            continue
        new = []
        for path, where in copies:
            found, node = _at(after, path)
            old_len = len(_at(before, path)[1]) if where is not None else None
            if not found or (where is not None and (not isinstance(node, list)
                                                    or len(node) != old_len)):
                break
            new.append(node if where is None else node[where])
        else:
            if all(n == new[0] for n in new) and new[0] != value:
                cfg[name] = new[0]
                changed.append(name)
    return changed
