"""The project's one base exception, the one for bad input, and how a bug is reported (no rclpy).

Every package's errors derive from :class:`AfvRideError`, each from one project base of its
own package or of this contract (``tests/architecture/test_errors.py``). Errors about what a
user gave (a file, a field, a value) derive from :class:`InputError`, which is also a
``ValueError`` so that numpy/scipy-style callers keep working; the CLI and the node runner
turn it, and only it, into one line naming the input and exit status 2 (where a library
raises ``ValueError``/``OSError`` on a user's input, the code that reads it converts it
there: :func:`user_path`). Anything else is a bug: :func:`internal_error`, exit 1. Per area
(callers catch these; the table is in docs/ARCHITECTURE.md, "What failures look like"):

* ``afv_dynamics``: ``ParameterFileError`` (model YAML), ``ComfortError`` (signals and
  weightings), ``BatchInputError``, ``WheelInputError``, ``StampError``;
* ``afv_interfaces``: ``SpecError`` (a setting outside its spec), ``StartParameterError``
  (start parameters a node does not take, under ``strict_parameters``), ``NamespaceError``;
* ``afv_terrain``: ``SettingError`` (a run's settings, a ``SpecError``), ``ProfileError``
  (road profiles and files), ``SamplingError``;
* ``afv_seat_opt``: ``SeatOptError``;
* ``afv_mobility``: ``RideLimitError``, ``CampaignError``;
* ``afv_data``: ``BagError`` (bags), ``DaqError`` (DAQ files), ``CompareError``;
* ``afv_ride``: ``CliError``, ``RunSpecError``, ``GraphSettingError``, ``GraphError``,
  ``LiveViewError``.
"""
from __future__ import annotations

import math
import os
import tempfile
import time
import traceback
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any


class AfvRideError(Exception):
    """Base of every error the project raises on purpose."""


class InputError(AfvRideError, ValueError):
    """Bad input from a user: the message names the file, field or value and what was expected."""


@contextmanager
def user_path(path: str | os.PathLike[str], doing: str,
              error: type[InputError] = InputError) -> Iterator[None]:
    """Inside: an ``OSError`` on ``path``, a file a user named, is ``error`` naming it.

    ``with user_path(path, 'write the plot'): fig.savefig(path)`` refuses a directory that
    does not exist as ``PATH: cannot write the plot: No such file or directory``.
    """
    try:
        yield
    except OSError as exc:
        raise error(f'{os.fspath(path)}: cannot {doing}: {exc.strerror or exc}') from None


#: Top-level modules only the ROS 2 installation provides (rclpy and the message packages).
ROS_MODULES = ('rclpy', 'rosidl_runtime_py', 'rosgraph_msgs', 'sensor_msgs', 'std_msgs',
               'std_srvs', 'diagnostic_msgs', 'rcl_interfaces', 'builtin_interfaces',
               'geometry_msgs')


def missing_ros(exc: BaseException) -> bool:
    """``exc`` says that ROS 2 is not importable here (no rclpy or message package)."""
    return isinstance(exc, ModuleNotFoundError) and (exc.name or '').split('.')[0] in ROS_MODULES


def internal_error(prog: str, exc: BaseException) -> str:
    """The one line that reports a bug (an exception that is not an :class:`InputError`).

    The full traceback goes to a file of its own (``<temp dir>/afv_ride/PROG-TIME-PID-*.txt``),
    which the line names: ``PROG: internal error: EXC; the full traceback is in FILE``. If the
    file cannot be written, the line says so and carries the traceback itself.
    """
    text = ''.join(traceback.format_exception(exc))
    stamp = time.strftime('%Y%m%dT%H%M%SZ', time.gmtime())
    what = f'{type(exc).__name__}: {exc}'
    try:
        folder = Path(tempfile.gettempdir()) / 'afv_ride'
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(
                'w', encoding='utf-8', dir=folder, suffix='.txt', delete=False,
                prefix=f'{prog.replace(" ", "_").replace("/", "_")}-{stamp}-{os.getpid()}-'
        ) as file:
            file.write(text)
    except OSError as write_error:
        return (f'{prog}: internal error: {what}; the traceback could not be written to a '
                f'file ({write_error}):\n{text.rstrip()}')
    return f'{prog}: internal error: {what}; the full traceback is in {file.name}'


def check_positive(value: Any, field: str, *, error: type[InputError] = InputError,
                   source: str | None = None, unit: str | None = None) -> float:
    """``value`` as a float if it is a finite number > 0, else ``error`` naming it.

    The message reads ``[source: ]field: expected a finite number > 0[ unit], got value``;
    each area passes its own error class (so callers catch what they always caught).
    """
    where = f'{source}: {field}' if source else field
    expected = f'a finite number > 0{f" {unit}" if unit else ""}'
    if isinstance(value, bool):
        raise error(f'{where}: expected {expected}, got {value!r}')
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise error(f'{where}: expected {expected}, got {value!r}') from None
    if not math.isfinite(number) or number <= 0.0:
        raise error(f'{where}: expected {expected}, got {value!r}')
    return number
