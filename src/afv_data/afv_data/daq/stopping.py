"""SIGINT/SIGTERM during an import: a request to stop between two messages (no rclpy).

The default SIGINT handler raises ``KeyboardInterrupt`` wherever the interpreter
is, e.g. half-way through writing a message, and the default SIGTERM handler
ends the process without closing the bag. :class:`StopSignals` replaces both
(main thread only, restored on exit) by handlers that only record the signal;
the importer polls :attr:`StopSignals.signal_number` between messages and stops
there, so the bag it closes holds exactly the messages it counted. Further
signals change nothing (the bag is always closed to its end).
"""
from __future__ import annotations

import signal
import threading
from types import FrameType

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def signal_name(signal_number: int) -> str:
    """``'SIGINT'`` for 2; ``'signal N'`` for a number that names no signal."""
    try:
        return signal.Signals(signal_number).name
    except ValueError:
        return f'signal {signal_number}'


class StopSignals:
    """Context manager: SIGINT/SIGTERM set :attr:`signal_number`.

    The first one handled counts (Python handles signals that arrive together in the order
    of their numbers).
    """

    def __init__(self) -> None:
        self.signal_number: int | None = None
        self._previous: dict[int, object] = {}

    def _handler(self, signum: int, frame: FrameType | None) -> None:  # noqa: ARG002
        if self.signal_number is None:
            self.signal_number = signum

    def __call__(self, written: int = 0) -> int | None:  # noqa: ARG002 - the importer's hook
        """The signal that asked to stop, or ``None`` (the importer's ``should_stop`` hook)."""
        return self.signal_number

    def __enter__(self) -> StopSignals:
        if threading.current_thread() is threading.main_thread():
            for sig in STOP_SIGNALS:
                self._previous[sig] = signal.signal(sig, self._handler)
        return self

    def __exit__(self, *exc) -> None:
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)
        self._previous.clear()
