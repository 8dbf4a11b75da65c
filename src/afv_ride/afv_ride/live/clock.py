"""The time axis of the live view: /clock when the graph has one, else the wall clock.

The server advertises the protocol's ``time`` capability and sends the viewer the graph's
current time, which the Foxglove app takes as the receive time of what follows. In fast mode
the terrain publishes /clock (simulation time, the message stamps' clock) several times per
wall second; in real-time mode there is no /clock and the stamps are the system clock. So:
the latest /clock value while /clock flows (at most every ``min_interval_s`` of wall time,
so that the time messages stay a small part of what a viewer is sent), the system clock
when no /clock came for ``clock_timeout_s``. Pure: the caller passes the clocks.
"""
from __future__ import annotations

import struct
import time
from collections.abc import Callable


def clock_ns_from_cdr(data: bytes) -> int:
    """The time of a serialized ``rosgraph_msgs/msg/Clock`` (CDR with its 4-byte
    encapsulation header) in ns; ``ValueError`` if it is not one.
    """
    if len(data) < 12 or data[0] != 0 or data[1] not in (0, 1):
        raise ValueError(f'not a CDR rosgraph_msgs/Clock message ({len(data)} bytes)')
    sec, nanosec = struct.unpack_from('<iI' if data[1] == 1 else '>iI', data, 4)
    return sec * 1_000_000_000 + nanosec


class LiveClock:
    """Which time to send the viewer, and when.

    ``on_clock(ns)`` for each /clock message and ``tick()`` on a periodic timer return the
    time to broadcast now, or None. ``graph_ns`` is the /clock time while /clock is fresh
    (the log time of the messages forwarded), else None (the server's own wall clock).
    """

    def __init__(self, clock_timeout_s: float = 1.0, min_interval_s: float = 0.02,
                 steady: Callable[[], float] = time.monotonic,
                 wall_ns: Callable[[], int] = time.time_ns) -> None:
        self.clock_timeout_s = clock_timeout_s
        self.min_interval_s = min_interval_s
        self._steady = steady
        self._wall_ns = wall_ns
        self.graph_ns: int | None = None
        self._clock_seen_at = -float('inf')    # steady time of the last /clock message
        self._sent_at = -float('inf')          # steady time of the last broadcast
        self._sent_ns: int | None = None

    def _due(self, now: float, value: int) -> int | None:
        if value == self._sent_ns or now - self._sent_at < self.min_interval_s:
            return None
        self._sent_at, self._sent_ns = now, value
        return value

    def on_clock(self, clock_ns: int) -> int | None:
        now = self._steady()
        self._clock_seen_at = now
        self.graph_ns = clock_ns
        return self._due(now, clock_ns)

    def tick(self) -> int | None:
        now = self._steady()
        if now - self._clock_seen_at <= self.clock_timeout_s:
            return self._due(now, self.graph_ns)   # the last /clock, if not sent yet
        self.graph_ns = None
        return self._due(now, self._wall_ns())
