"""One BLAS thread while a serial campaign runs in this process.

The cases multiply 28 x 28 matrices: BLAS threads only cost here (a 1000-case campaign ran
7x slower with two OpenBLAS threads than with one on the 2-core machine, the threads
spinning against each other and the other processes). Dask's workers get
``OPENBLAS_NUM_THREADS=1`` before numpy loads; in this process numpy is loaded already, so
the loaded OpenBLAS libraries (numpy's and scipy's wheels each bundle one) are told through
their ``*openblas_set_num_threads*`` entry points, as threadpoolctl does (not a dependency
of this project), and restored afterwards. Where none is found, nothing changes.
"""
from __future__ import annotations

import contextlib
import ctypes
from collections.abc import Iterator

_SET = ('scipy_openblas_set_num_threads64_', 'scipy_openblas_set_num_threads',
        'openblas_set_num_threads64_', 'openblas_set_num_threads')
_GET = ('scipy_openblas_get_num_threads64_', 'scipy_openblas_get_num_threads',
        'openblas_get_num_threads64_', 'openblas_get_num_threads')


def _loaded_openblas() -> list[str]:
    try:
        with open('/proc/self/maps', encoding='utf-8') as maps:
            paths = {line.split()[-1] for line in maps if 'openblas' in line.lower()}
    except OSError:
        return []
    return sorted(p for p in paths if p.startswith('/'))


def _entry(lib: ctypes.CDLL, names: tuple[str, ...]):
    for name in names:
        function = getattr(lib, name, None)
        if function is not None:
            return function
    return None


@contextlib.contextmanager
def single_blas_thread() -> Iterator[None]:
    restore = []
    for path in _loaded_openblas():
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        setter, getter = _entry(lib, _SET), _entry(lib, _GET)
        if setter is None or getter is None:
            continue
        getter.restype = ctypes.c_int
        restore.append((setter, int(getter())))
        setter(ctypes.c_int(1))
    try:
        yield
    finally:
        for setter, count in restore:
            setter(ctypes.c_int(count))
