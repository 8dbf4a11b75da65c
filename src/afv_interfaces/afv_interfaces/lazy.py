"""Names of a package loaded from their submodule on first use (PEP 562).

A package ``__init__`` that re-exports its submodules' names eagerly makes every importer of
one light submodule (a settings or options module the CLI reads to build its parsers) pay
for the heavy ones (scipy, rosbags). With :func:`lazy_exports` the package's names stay
``from package import name`` as before, and each submodule is imported when a name of it is
first asked for::

    __all__, __getattr__, __dir__ = lazy_exports(__name__, {
        '.params': ('ModelParams', 'load_preset'),
        '.stepper': ('simulate',),
    })
"""
from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Mapping, Sequence
from typing import Any


def lazy_exports(package: str, modules: Mapping[str, Sequence[str]]
                 ) -> tuple[list[str], Callable[[str], Any], Callable[[], list[str]]]:
    """``(__all__, __getattr__, __dir__)`` of ``package``: each name of ``modules[sub]`` is
    ``sub``'s (a module name relative to ``package``, e.g. ``'.params'``), imported when the
    name is first read and then kept in the package's namespace.
    """
    where = {name: module for module, names in modules.items() for name in names}

    def __getattr__(name: str) -> Any:      # noqa: N807 (the module hook's own name)
        module = where.get(name)
        if module is None:
            raise AttributeError(f'module {package!r} has no attribute {name!r}')
        value = getattr(importlib.import_module(module, package), name)
        setattr(sys.modules[package], name, value)
        return value

    def __dir__() -> list[str]:             # noqa: N807
        return sorted(set(vars(sys.modules[package])) | set(where))

    return list(where), __getattr__, __dir__
