"""What every executable of the project does first (standard library only, no rclpy).

Two things must hold from the first line of a program, before rclpy, numpy and the
nodes are imported (seconds on a busy machine):

* **Stop signals.** :class:`StopSignals` takes SIGINT and SIGTERM, the one mechanism of
  every program of the project. Until ROS is up, the first one raises
  ``KeyboardInterrupt`` in the main thread: the imports and the set-up are abandoned and
  the program exits cleanly (:func:`entry`: status 0 for a node, 130 for ``afv-ride``).
  A loop that must stop between two steps holds a :class:`StopRequest`: a spinning node
  (:func:`afv_interfaces.runner.spin_node`, the composed graph, ``afv-ride daq replay``)
  or the DAQ import (its ``should_stop`` hook). While it is held a signal is only
  recorded; the loop stops between two callbacks (two messages) and cleans up with its
  context still valid, so that no callback publishes on a context shut down under it
  (rclpy's own handlers, which shut the context down from the signal, are not
  installed), and a message published is always counted. Further signals change
  nothing: the clean-up runs to its end, and at the very end of :func:`entry` both
  signals are ignored, so that the interpreter's own shutdown cannot be interrupted either.
* **DDS on the loopback.** :func:`localhost_only` points Fast DDS at the project's
  loopback profile (``fastdds_loopback.xml``) unless the caller chose a profile of their
  own. It runs before every ``rclpy.init`` of the project.

Console scripts name a function of a tiny ``<package>.entry_points`` module, which calls
:func:`entry` with the module to import; the heavy import happens under the handlers.
"""
from __future__ import annotations

import contextlib
import importlib
import os
import signal
import sys
import threading
from collections.abc import Iterator, Mapping
from types import FrameType

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)

#: Fast DDS 2.x reads its XML profiles from this variable (rmw_fastrtps_cpp of Jazzy ships
#: Fast DDS 2.14; Fast DDS 3 reads FASTDDS_DEFAULT_PROFILES_FILE, which 2.14 ignores).
PROFILE_VARIABLE = 'FASTRTPS_DEFAULT_PROFILES_FILE'
RANGE_VARIABLE = 'ROS_AUTOMATIC_DISCOVERY_RANGE'
#: The middlewares the profile applies to (unset RMW_IMPLEMENTATION: rmw_fastrtps_cpp).
FASTDDS_RMWS = ('', 'rmw_fastrtps_cpp', 'rmw_fastrtps_dynamic_cpp')
PROFILE_NAME = 'fastdds_loopback.xml'


def signal_name(signal_number: int) -> str:
    """``'SIGINT'`` for 2; ``'signal N'`` for a number that names no signal."""
    try:
        return signal.Signals(signal_number).name
    except ValueError:
        return f'signal {signal_number}'


class StopSignals:
    """SIGINT and SIGTERM of this process (main thread only; a no-op elsewhere).

    ``raising``: the first signal raises ``KeyboardInterrupt`` (set-up, imports). Otherwise
    signals are only recorded (a running loop): :attr:`requested` is the first one's
    number (Python handles signals that arrive together in the order of their numbers),
    :attr:`count` how many arrived. Once one is recorded, none raises any more.
    """

    def __init__(self, raising: bool = True) -> None:
        self.raising = raising
        self.requested: int | None = None
        self.count = 0
        self._previous: dict[int, object] = {}

    def _handler(self, signum: int, frame: FrameType | None) -> None:  # noqa: ARG002
        self.count += 1
        if self.requested is None:
            self.requested = signum
            if self.raising:
                raise KeyboardInterrupt

    def install(self) -> StopSignals:
        if threading.current_thread() is threading.main_thread():
            for sig in STOP_SIGNALS:
                self._previous[sig] = signal.signal(sig, self._handler)
        return self

    def restore(self) -> None:
        """Put back the handlers found by :meth:`install`."""
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)
        self._previous.clear()

    def ignore(self) -> None:
        """Ignore both signals from now on (the process is ending)."""
        if threading.current_thread() is threading.main_thread():
            for sig in STOP_SIGNALS:
                signal.signal(sig, signal.SIG_IGN)
        self._previous.clear()


_current: StopSignals | None = None


@contextlib.contextmanager
def stop_signals(raising: bool = True) -> Iterator[StopSignals]:
    """The process's :class:`StopSignals`: the one :func:`entry` installed, else a new one
    (``raising`` as given) installed for the block and restored after it.
    """
    global _current
    if _current is not None:
        yield _current
        return
    stop = _current = StopSignals(raising).install()
    try:
        yield stop
    finally:
        _current = None
        stop.restore()


class StopRequest:
    """SIGINT/SIGTERM recorded, not raised, until :meth:`release`: for a loop that stops
    between two steps and then cleans up. It asks ``is_set()`` (as a ``threading.Event``)
    or calls the request (``should_stop(...)``, the DAQ importer's hook): the number of
    the signal that asked to stop, or None.

    It uses the process's :class:`StopSignals` (a new one when there is none), so a stop
    asked here is the program's: the signals that follow it do not raise afterwards either
    (the program can say what it stopped, e.g. where the bag is). Without a signal, the
    process's handling is as before once released. Requests nest (the outer one's mode
    comes back when the inner one is released).
    """

    def __init__(self) -> None:
        global _current
        self._own = _current is None
        if self._own:
            _current = StopSignals(raising=False).install()
        self._stop = _current
        self._raising = self._stop.raising
        self._stop.raising = False

    def is_set(self) -> bool:
        return self._stop.requested is not None

    @property
    def signal_number(self) -> int | None:
        return self._stop.requested

    def __call__(self, *progress: object) -> int | None:  # noqa: ARG002 - a hook's arguments
        """:attr:`signal_number` (a ``should_stop`` hook, e.g. ``should_stop(written)``)."""
        return self._stop.requested

    def release(self) -> None:
        global _current
        if self._own:
            if _current is self._stop:
                _current = None
            self._stop.restore()
        else:
            self._stop.raising = self._raising

    def __enter__(self) -> StopRequest:
        return self

    def __exit__(self, *exc) -> None:
        self.release()


def entry(module: str, function: str = 'main', interrupted: int = 0) -> int:
    """Console-script body: take the stop signals, import ``module``, run ``function()``.

    A signal before the program has taken over (during the imports, while it parses its
    command line) ends it with status ``interrupted`` and no traceback.
    """
    global _current
    stop = _current = StopSignals(raising=True).install()
    try:
        return getattr(importlib.import_module(module), function)()
    except KeyboardInterrupt:
        return interrupted
    finally:
        stop.ignore()
        _current = None
        for stream in (sys.stdout, sys.stderr):
            with contextlib.suppress(Exception):
                stream.flush()


# --- DDS on the loopback ------------------------------------------------------------------
def loopback_profile() -> str | None:
    """Path of the project's Fast DDS loopback profile (None if it is not installed)."""
    from importlib.resources import files
    path = files('afv_interfaces') / PROFILE_NAME
    return str(path) if path.is_file() else None


def _same_file(a: str, b: str) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def uses_loopback_profile(env: Mapping[str, str] | None = None) -> bool:
    """Whether ``env`` (default: this process's) runs Fast DDS with the loopback profile."""
    env = os.environ if env is None else env
    profile, ours = env.get(PROFILE_VARIABLE, ''), loopback_profile()
    return (env.get('RMW_IMPLEMENTATION', '') in FASTDDS_RMWS and ours is not None
            and bool(profile) and _same_file(profile, ours))


def dds_is_loopback(env: Mapping[str, str] | None = None) -> bool:
    """Whether DDS started in ``env`` stays on the loopback: the loopback profile (with a
    range other than LOCALHOST, which would add rmw's 0.0.0.0 locator), or rmw's LOCALHOST
    range (another middleware, or a profile of the user's own).
    """
    env = os.environ if env is None else env
    if uses_loopback_profile(env):
        return (env.get(RANGE_VARIABLE) != 'LOCALHOST' and env.get('ROS_LOCALHOST_ONLY') != '1'
                and not env.get('FASTDDS_BUILTIN_TRANSPORTS'))
    return env.get(RANGE_VARIABLE) == 'LOCALHOST'


def localhost_only() -> None:
    """Keep DDS on the loopback, whatever the caller's environment (before ``rclpy.init``).

    With Fast DDS and no profile set by the caller (or ours): the loopback profile, and
    ``ROS_AUTOMATIC_DISCOVERY_RANGE=SYSTEM_DEFAULT`` so that rmw applies nothing over it
    (``ROS_LOCALHOST_ONLY`` and ``FASTDDS_BUILTIN_TRANSPORTS`` dropped for the same reason).
    A profile of the caller's own is kept (a networked graph) with the caller's discovery
    range, LOCALHOST when unset; any other middleware gets LOCALHOST.
    """
    env = os.environ
    profile, ours = env.get(PROFILE_VARIABLE, ''), loopback_profile()
    fastdds = env.get('RMW_IMPLEMENTATION', '') in FASTDDS_RMWS
    if fastdds and ours is not None and (not profile or _same_file(profile, ours)):
        env[PROFILE_VARIABLE] = ours
        env[RANGE_VARIABLE] = 'SYSTEM_DEFAULT'
        env.pop('ROS_LOCALHOST_ONLY', None)
        env.pop('FASTDDS_BUILTIN_TRANSPORTS', None)
    elif fastdds and profile:
        env.setdefault(RANGE_VARIABLE, 'LOCALHOST')
    else:
        env[RANGE_VARIABLE] = 'LOCALHOST'


if __name__ == '__main__':
    # ``python -m afv_interfaces.executables``: the DDS environment as shell assignments.
    import shlex
    localhost_only()
    for name in (PROFILE_VARIABLE, RANGE_VARIABLE):
        if name in os.environ:
            print(f'export {name}={shlex.quote(os.environ[name])}')
    for name in ('ROS_LOCALHOST_ONLY', 'FASTDDS_BUILTIN_TRANSPORTS'):
        if name not in os.environ:
            print(f'unset {name}')
