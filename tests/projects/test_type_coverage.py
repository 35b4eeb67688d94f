"""The type-hint share script of the study project: what it counts, its exit code, and the
library's own share (issue 28: at least 90 % of the public functions and methods)."""
import os.path as osp
import textwrap

from conftest import REPO, run_python

from projects.synthtown_study.synthtown_study import type_coverage
from projects.synthtown_study.synthtown_study.type_coverage import (
    TOP_LEVEL,
    main,
    scan_package,
    scan_source,
    summarize,
)


def _by_name(source):
    return {i.qualname: i for i in scan_source(textwrap.dedent(source))}


def _write_package(root, files):
    for rel, source in files.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(source))
    return str(root)


def test_annotated_function_counts_and_missing_return_does_not():
    found = _by_name('''
        def full(a: int, b: str = 'x', *args, c: float = 1.0, **kwargs) -> int:
            return a
        def no_return(a: int):
            return a
        def no_param(a, b: int) -> None:
            pass
        def nothing() -> None:
            pass
        async def coro(x: int) -> int:
            return x
    ''')
    assert found['full'].annotated and found['full'].missing == []
    assert not found['no_return'].annotated and found['no_return'].missing == ['return']
    assert found['no_param'].missing == ['a']
    assert found['nothing'].annotated
    assert found['coro'].annotated


def test_self_cls_and_init_rules():
    found = _by_name('''
        class Box:
            def __init__(self, size: float):
                self.size = size
            def volume(self) -> float:
                return self.size ** 3
            @classmethod
            def unit(cls) -> 'Box':
                return cls(1.0)
            @staticmethod
            def scale(self, k: float) -> float:   # a staticmethod's first parameter counts
                return k
            def grow(self, k) -> None:
                self.size *= k

        class Partial:
            def __init__(self, size):
                self.size = size
    ''')
    assert found['Box.__init__'].annotated                 # no return annotation needed
    assert found['Box.volume'].annotated and found['Box.unit'].annotated
    assert found['Box.scale'].missing == ['self']
    assert found['Box.grow'].missing == ['k']
    assert found['Partial.__init__'].missing == ['size']


def test_private_names_are_skipped():
    found = _by_name('''
        def _helper(x):
            return x
        class _Private:
            def method(self, x):
                return x
        class Public:
            def _hidden(self, x):
                return x
            def __repr__(self):
                return 'Public'
            class Inner:
                def shown(self, x):
                    return x
        def outer() -> None:
            def nested(x):
                return x
    ''')
    assert sorted(found) == ['Public.Inner.shown', 'outer']


def test_per_subpackage_shares_and_private_modules(tmp_path):
    pkg = _write_package(tmp_path / 'pkg', {
        '__init__.py': 'def top(a: int) -> int:\n    return a\n',
        'core/__init__.py': '',
        'core/math.py': '''
            def good(a: int) -> int:
                return a
            def bad(a):
                return a
        ''',
        'core/deep/more.py': 'def good2() -> None:\n    pass\n',
        'io/files.py': 'def bad2(path) -> None:\n    pass\n',
        'io/_internal.py': 'def ignored(x):\n    return x\n',
    })
    found = scan_package(pkg)
    assert sorted(found) == sorted([TOP_LEVEL, 'core', 'io'])
    rows = {name: (done, total) for name, done, total, _ in summarize(found)}
    assert rows == {TOP_LEVEL: (1, 1), 'core': (2, 3), 'io': (0, 1), 'overall': (3, 5)}


def test_threshold_exit_code_and_listing(tmp_path, capsys):
    pkg = _write_package(tmp_path / 'pkg', {
        'a.py': '''
            def one(x: int) -> int:
                return x
            def two(x: int) -> int:
                return x
            def three(x: int) -> int:
                return x
            def four(x):
                return x
        ''',
    })
    assert main([pkg]) == 1                         # 75 % < the default 90 %
    assert '75.0 %' in capsys.readouterr().out
    assert main([pkg, '--min', '0.75']) == 0
    assert main([pkg, '--min', '0.76']) == 1
    capsys.readouterr()
    assert main([pkg, '--min', '0', '--list']) == 0
    out = capsys.readouterr().out
    assert 'four' in out and '(missing: x, return)' in out
    assert 'one' not in out.split('not fully annotated')[1]


def test_library_is_at_least_90_percent_annotated():
    found = scan_package(osp.join(REPO, 'asyncdepth_plugin'))
    done, total, frac = summarize(found)[-1][1:]
    assert total > 150                              # it did find the library's functions
    todo = [f'{i.path}:{i.line} {i.qualname}' for infos in found.values() for i in infos
            if not i.annotated]
    assert frac >= 0.9, f'{done}/{total} annotated; not fully annotated:\n' + '\n'.join(todo)


def test_runs_as_a_module_from_the_repository_root():
    assert type_coverage.__name__.endswith('type_coverage')
    proc = run_python(['-m', 'projects.synthtown_study.synthtown_study.type_coverage',
                       'asyncdepth_plugin', '--min', '0'], timeout=120)
    lines = proc.stdout.splitlines()
    assert lines[0].split() == ['subpackage', 'annotated', 'total', 'share']
    assert any(line.startswith('datasets') for line in lines)
    assert lines[-1].startswith('overall') and lines[-1].endswith('%')
