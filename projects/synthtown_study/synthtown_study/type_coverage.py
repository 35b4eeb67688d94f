"""The type-hint share of a package's public functions and methods, read from its source.

Run from the repository root::

    python -m projects.synthtown_study.synthtown_study.type_coverage asyncdepth_plugin
    python -m projects.synthtown_study.synthtown_study.type_coverage asyncdepth_plugin --list

Counted ("public"): functions at module level and methods of classes at module level (or
nested in such classes) whose names do not start with ``_``, and the ``__init__`` of those
classes; classes whose names start with ``_``, functions nested in functions and modules whose
names start with ``_`` (other than ``__init__.py``) are skipped. A function is fully annotated
when every parameter except the first of a method (``self``/``cls``; not of a
``staticmethod``) and ``*args``/``**kwargs`` has an annotation and it has a return annotation
(``__init__`` needs none). The source is parsed, not imported.

The share is printed per subpackage (modules directly in the package are grouped as
``(top level)``) and overall; the command exits 1 when the overall share is below ``--min``.
"""
import argparse
import ast
import os
import os.path as osp
import sys
from dataclasses import dataclass, field
from typing import Dict, Iterator, List, Optional, Sequence, Tuple, Union

__all__ = ['FunctionInfo', 'scan_source', 'scan_package', 'summarize', 'main']

TOP_LEVEL = '(top level)'

FunctionDef = Union[ast.FunctionDef, ast.AsyncFunctionDef]


@dataclass
class FunctionInfo:
    """One public function or method and what its signature lacks.

    Attributes:
        path: The source file.
        line: Line of the ``def``.
        qualname: ``name`` or ``Class.name``.
        missing: Names of the parameters without an annotation, then ``'return'`` when the
            return annotation is missing; empty when fully annotated.
    """
    path: str
    line: int
    qualname: str
    missing: List[str] = field(default_factory=list)

    @property
    def annotated(self) -> bool:
        return not self.missing


def _is_staticmethod(node: FunctionDef) -> bool:
    for dec in node.decorator_list:
        if isinstance(dec, ast.Name) and dec.id == 'staticmethod':
            return True
        if isinstance(dec, ast.Attribute) and dec.attr == 'staticmethod':
            return True
    return False


def _missing_annotations(node: FunctionDef, is_method: bool) -> List[str]:
    args = node.args
    positional = list(args.posonlyargs) + list(args.args)
    if is_method and not _is_staticmethod(node) and positional:
        positional = positional[1:]                     # self / cls
    missing = [a.arg for a in positional + list(args.kwonlyargs) if a.annotation is None]
    if node.returns is None and node.name != '__init__':
        missing.append('return')
    return missing


def _public_functions(body: Sequence[ast.stmt], prefix: str = ''
                      ) -> Iterator[Tuple[FunctionDef, str, bool]]:
    """(node, qualname, is_method) of the public functions in a module or class body."""
    in_class = bool(prefix)
    for node in body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            if not node.name.startswith('_') or (in_class and node.name == '__init__'):
                yield node, prefix + node.name, in_class
        elif isinstance(node, ast.ClassDef) and not node.name.startswith('_'):
            yield from _public_functions(node.body, f'{prefix}{node.name}.')


def scan_source(source: str, path: str = '<string>') -> List[FunctionInfo]:
    """The public functions and methods of one module's source text."""
    tree = ast.parse(source, filename=path)
    return [FunctionInfo(path, node.lineno, qualname, _missing_annotations(node, is_method))
            for node, qualname, is_method in _public_functions(tree.body)]


def _module_files(package: str) -> Iterator[str]:
    for root, dirs, files in os.walk(package):
        dirs[:] = sorted(d for d in dirs if not d.startswith(('.', '_')))
        for name in sorted(files):
            if name.endswith('.py') and (name == '__init__.py' or not name.startswith('_')):
                yield osp.join(root, name)


def subpackage_of(path: str, package: str) -> str:
    """The first folder of ``path`` below ``package``, or :data:`TOP_LEVEL`."""
    parts = osp.relpath(path, package).split(os.sep)
    return parts[0] if len(parts) > 1 else TOP_LEVEL


def scan_package(package: str) -> Dict[str, List[FunctionInfo]]:
    """Public functions and methods of every module under the folder ``package``, by
    subpackage (:func:`subpackage_of`)."""
    if not osp.isdir(package):
        raise FileNotFoundError(f'{package!r} is not a folder (pass the package folder, '
                                'e.g. asyncdepth_plugin, from the repository root)')
    found: Dict[str, List[FunctionInfo]] = {}
    for path in _module_files(package):
        with open(path, encoding='utf-8') as f:
            infos = scan_source(f.read(), path)
        found.setdefault(subpackage_of(path, package), []).extend(infos)
    return found


def share(infos: Sequence[FunctionInfo]) -> float:
    """Fraction of ``infos`` that are fully annotated (1.0 when there are none)."""
    return sum(i.annotated for i in infos) / len(infos) if infos else 1.0


def summarize(found: Dict[str, List[FunctionInfo]]) -> List[Tuple[str, int, int, float]]:
    """(name, annotated, total, share) per subpackage, sorted by name with the top level
    first, then ``'overall'``."""
    names = sorted(found, key=lambda n: (n != TOP_LEVEL, n))
    rows = [(n, sum(i.annotated for i in found[n]), len(found[n]), share(found[n]))
            for n in names]
    everything = [i for n in names for i in found[n]]
    rows.append(('overall', sum(i.annotated for i in everything), len(everything),
                 share(everything)))
    return rows


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(
        prog='python -m projects.synthtown_study.synthtown_study.type_coverage',
        description='Type-hint share of the public functions and methods of a package.')
    parser.add_argument('package', help='folder of the package, e.g. asyncdepth_plugin')
    parser.add_argument('--min', type=float, default=0.9,
                        help='exit 1 when the overall share is below this (default 0.9)')
    parser.add_argument('--list', action='store_true',
                        help='list the functions that are not fully annotated')
    args = parser.parse_args(argv)

    found = scan_package(args.package)
    rows = summarize(found)
    width = max(len(r[0]) for r in rows)
    print(f'{"subpackage":<{width}}  annotated  total  share')
    for name, done, total, frac in rows:
        if name == 'overall':
            print('-' * (width + 25))
        print(f'{name:<{width}}  {done:>9}  {total:>5}  {100 * frac:5.1f} %')
    if args.list:
        todo = [i for n in sorted(found) for i in found[n] if not i.annotated]
        print(f'\nnot fully annotated ({len(todo)}):')
        for info in todo:
            print(f'  {info.path}:{info.line}  {info.qualname}  '
                  f'(missing: {", ".join(info.missing)})')
    overall = rows[-1][3]
    if overall < args.min:
        print(f'\noverall share {100 * overall:.1f} % is below --min {100 * args.min:.1f} %',
              file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
