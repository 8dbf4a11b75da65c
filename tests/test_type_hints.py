"""Every public function and method of every package is fully annotated (issue 9).

Public API is what a module exports: the names in its ``__all__`` or, without one, its names
that do not start with ``_``, restricted to the functions and classes the module defines
itself (a re-export is checked where it is defined). For a class that is its public methods,
static and class methods, properties (their getter's return) and ``__init__``. Excluded: private
modules (a path component starting with ``_``, such as ``__main__``), the test helper modules
(``testing``), private names, and nested functions. Each parameter but ``self``/``cls``, ``*args``
and ``**kwargs`` needs an annotation, and so does each return but ``__init__``'s.

Modules are found on disk, without importing them, and each is one test. A module that fails
to import for a missing ROS 2 module (the Python 3.12 run, which has no rclpy) is reported as
skipped by the suite's conftest; any other import error fails the test. Importing a module,
private ones (``__main__``) included, prints nothing: a walk of the packages, such as this
one, would otherwise write to stdout.
"""
from __future__ import annotations

import importlib
import importlib.util
import inspect
import pkgutil
import subprocess
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from types import ModuleType

import pytest

#: Every package of the project (a folder of src/ with a package.xml).
PACKAGES = tuple(sorted(manifest.parent.name for manifest in
                        (Path(__file__).resolve().parents[1] / 'src').glob('*/package.xml')))


def _is_public_module(name: str) -> bool:
    parts = name.split('.')
    return not any(part.startswith('_') or part.startswith('test') for part in parts)


def _module_names(package: str) -> Iterator[str]:
    """The modules of ``package`` and its subpackages, found on disk (nothing is imported)."""
    spec = importlib.util.find_spec(package)
    assert spec is not None and spec.submodule_search_locations, f'{package} is not installed'
    pending = [(package, list(spec.submodule_search_locations))]
    while pending:
        prefix, paths = pending.pop()
        for info in pkgutil.iter_modules(paths, prefix + '.'):
            yield info.name
            if info.ispkg:
                pending.append((info.name, [f'{path}/{info.name.rsplit(".", 1)[1]}'
                                            for path in paths]))


ALL_MODULES = sorted(name for package in PACKAGES for name in (package, *_module_names(package)))
PUBLIC_MODULES = [name for name in ALL_MODULES if _is_public_module(name)]


def _missing_annotations(function: Callable, where: str, returns: bool = True) -> list[str]:
    try:
        signature = inspect.signature(function)
    except (TypeError, ValueError):  # builtins without a signature
        return []
    missing = [f'{where}({name})' for name, parameter in signature.parameters.items()
               if name not in ('self', 'cls')
               and parameter.kind not in (parameter.VAR_POSITIONAL, parameter.VAR_KEYWORD)
               and parameter.annotation is inspect.Parameter.empty]
    if returns and signature.return_annotation is inspect.Signature.empty:
        missing.append(f'{where} -> ?')
    return missing


def _class_members(cls: type) -> Iterator[tuple[str, Callable, bool]]:
    """(name, function, whether its return needs an annotation) of a class's public API."""
    for name, member in vars(cls).items():
        if name.startswith('_') and name != '__init__':
            continue
        if isinstance(member, (staticmethod, classmethod)):
            member = member.__func__
        if isinstance(member, property):
            if member.fget is not None:
                yield name, member.fget, True
        elif inspect.isfunction(member):
            yield name, member, name != '__init__'


def missing_annotations(module: ModuleType) -> list[str]:
    """``module.function(parameter)`` and ``module.function -> ?`` for what lacks a hint."""
    names = getattr(module, '__all__', None) or [n for n in vars(module)
                                                 if not n.startswith('_')]
    missing = []
    for name in names:
        obj = getattr(module, name, None)
        if getattr(obj, '__module__', None) != module.__name__:
            continue  # imported from elsewhere: checked where it is defined
        where = f'{module.__name__}.{name}'
        if inspect.isfunction(obj):
            missing += _missing_annotations(obj, where)
        elif inspect.isclass(obj):
            for member_name, function, returns in _class_members(obj):
                missing += _missing_annotations(function, f'{where}.{member_name}', returns)
    return missing


def test_modules_are_found() -> None:
    """The walk on disk finds the packages' modules, subpackages included."""
    assert 'afv_dynamics.model.params' in PUBLIC_MODULES
    assert 'afv_ride.cli.sweep' in PUBLIC_MODULES
    assert not [name for name in PUBLIC_MODULES if '__main__' in name or '.testing' in name]


def test_missing_annotations_are_listed() -> None:
    """The check itself finds what is missing, and nothing where everything is annotated."""
    module = ModuleType('example')

    def unannotated(x, y: int, *args, **kwargs):
        return x

    class Example:
        def __init__(self, a) -> None:
            pass

        def method(self, b: float):
            return b

        @property
        def value(self):
            return 1

        def _private(self, c):
            return c

    for obj in (unannotated, Example):
        obj.__module__ = 'example'
        setattr(module, obj.__name__, obj)
    assert missing_annotations(module) == [
        'example.unannotated(x)', 'example.unannotated -> ?', 'example.Example.__init__(a)',
        'example.Example.method -> ?', 'example.Example.value -> ?']


def test_importing_a_module_prints_nothing() -> None:
    """Every module, imported in a fresh interpreter, leaves stdout empty (those that need a
    missing ROS 2 module are left out, as above).
    """
    script = ('import importlib, sys\n'
              'for name in sys.argv[1:]:\n'
              '    try:\n'
              '        importlib.import_module(name)\n'
              '    except ModuleNotFoundError as exc:\n'
              f'        if (exc.name or "").split(".")[0] in {PACKAGES!r}:\n'
              '            raise\n')
    done = subprocess.run([sys.executable, '-c', script, *ALL_MODULES], capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert done.stdout == '', f'a module printed at import:\n{done.stdout[:500]}'


@pytest.mark.parametrize('module_name', PUBLIC_MODULES)
def test_public_api_is_annotated(module_name: str) -> None:
    module = importlib.import_module(module_name)  # a missing ROS module: skipped (conftest)
    missing = missing_annotations(module)
    assert not missing, f'{len(missing)} missing type hints:\n' + '\n'.join(missing)
