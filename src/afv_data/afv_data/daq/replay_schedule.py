"""When a DAQ replay publishes each message and which stamp it carries (pure Python, no rclpy).

A :class:`ReplaySchedule` is the timing of one replay (:mod:`afv_ride.nodes.daq_replay_node`).
The node reads the bag; at each timer call it passes in the steady-clock reading and the
graph clock's reading (integer ns, :meth:`ReplaySchedule.start_tick`), then offers the
messages one by one in the bag's order (:meth:`ReplaySchedule.take`): the schedule says
whether each goes out now and with which stamp. Tests drive it with a fake clock.

* Start offset: messages before ``first_ns`` (the bag's first time + ``start_offset_s``) are
  not played (:meth:`ReplaySchedule.in_play`).
* Anchor (real time): the first message taken goes out at once, stamped with the graph clock
  then; message ``t`` is due at ``steady0 + (t - t0) / rate`` and stamped
  ``stamp0 + (t - t0) / rate``, ``t0`` its bag time. The stamps keep the recording's spacing
  exactly (divided by ``rate``), whenever the messages actually go out.
* Rate change (:meth:`ReplaySchedule.set_rate`): the mapping bag time -> steady time and stamp
  is re-anchored at the current play position (not beyond the next message, when behind,
  nor before the last one out), so it stays continuous and the stamps increasing.
* Loop (:meth:`ReplaySchedule.next_pass`): pass ``k`` is shifted by ``k * (span + period)`` of
  bag time, ``span`` being last minus first played bag time of the first pass and ``period``
  the mean spacing (``span / (count - 1)``; 1 s for a single message): the first message of a
  pass follows the last of the previous one by one period.
* Catch-up after a stall (a starved process, a debugger): the overdue messages go out at the
  next call, in order, with their own stamps (none skipped, none re-stamped), at most
  ``max_per_tick`` per call; the rest follow at the next calls.
* ``fast``: no pacing, every message is due; at most ``max_per_tick`` per call and the stamp
  is the effective bag time (the ``/clock`` value published with it).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from afv_data.daq.errors import DaqError

FAST_BATCH = 200                # messages per call in fast mode
REALTIME_MAX_PER_TICK = 5000    # messages per call at most in real time (catch-up)
SINGLE_MESSAGE_PERIOD_NS = 1_000_000_000   # loop period of a one-message pass


def check_rate(rate: float) -> float:
    if not (isinstance(rate, (int, float)) and math.isfinite(rate) and rate > 0):
        raise DaqError(f'rate: expected a finite factor > 0, got {rate!r}')
    return float(rate)


@dataclass(frozen=True)
class Anchor:
    """One play position: steady time, effective bag time and stamp of the same instant."""

    steady_ns: int
    bag_ns: int
    stamp_ns: int


@dataclass(frozen=True)
class Release:
    """A message that goes out now: its effective bag time (``/clock`` in fast mode) and stamp."""

    effective_ns: int
    stamp_ns: int


class ReplaySchedule:
    """The timing of one replay: which message goes out at a clock reading, with which stamp."""

    def __init__(self, rate: float = 1.0, fast: bool = False, first_ns: int = 0,
                 max_per_tick: int | None = None) -> None:
        self.rate = check_rate(rate)
        self.fast = bool(fast)
        self.first_ns = int(first_ns)
        self.max_per_tick = int(max_per_tick if max_per_tick is not None else
                                FAST_BATCH if self.fast else REALTIME_MAX_PER_TICK)
        if self.max_per_tick < 1:
            raise ValueError(f'max_per_tick: expected >= 1, got {max_per_tick}')
        self.anchor: Anchor | None = None
        self.loops = 0
        self.loop_length_ns: int | None = None     # span + period, known after the first pass
        self.pass_released = 0                     # messages taken in the current pass
        self._pass_first_ns: int | None = None
        self._pass_last_ns: int | None = None
        self._last_effective_ns: int | None = None
        self._now_ns = 0
        self._clock_now_ns = 0
        self._budget = 0

    # --- times -------------------------------------------------------------------------
    def in_play(self, t_ns: int) -> bool:
        """Whether the message at bag time ``t_ns`` is played (at or after the start offset)."""
        return t_ns >= self.first_ns

    def effective_ns(self, t_ns: int) -> int:
        """Bag time shifted by the passes played so far (monotonic over the loops)."""
        return t_ns + self.loops * self.loop_length_ns if self.loops else t_ns

    def _scaled(self, bag_delta_ns: int, rate: float | None = None) -> int:
        return int(round(bag_delta_ns / (rate or self.rate)))

    def due_ns(self, t_ns: int) -> int | None:
        """Steady time at which the message at bag time ``t_ns`` (current pass) is due
        (None: at once: fast mode, or before the anchor).
        """
        if self.fast or self.anchor is None:
            return None
        return self.anchor.steady_ns + self._scaled(self.effective_ns(t_ns) - self.anchor.bag_ns)

    def stamp_ns(self, t_ns: int) -> int:
        """Stamp of the message at bag time ``t_ns`` of the current pass (after the anchor)."""
        effective = self.effective_ns(t_ns)
        if self.fast:
            return effective
        return self.anchor.stamp_ns + self._scaled(effective - self.anchor.bag_ns)

    # --- the schedule ------------------------------------------------------------------
    def start_tick(self, now_ns: int, clock_now_ns: int) -> None:
        """A timer call at steady time ``now_ns``, graph clock ``clock_now_ns``."""
        self._now_ns, self._clock_now_ns = int(now_ns), int(clock_now_ns)
        self._budget = self.max_per_tick

    def take(self, t_ns: int) -> Release | None:
        """The message at bag time ``t_ns`` (the next in play) goes out now, or None: not due
        yet, or this call's budget is spent (offer it again at the next call).
        """
        if self._budget <= 0:
            return None
        if self.anchor is None:     # play start: out now, stamped with the graph clock now
            self.anchor = Anchor(self._now_ns, self.effective_ns(t_ns), self._clock_now_ns)
        due = self.due_ns(t_ns)
        if due is not None and due > self._now_ns:
            return None
        self._budget -= 1
        release = Release(self.effective_ns(t_ns), self.stamp_ns(t_ns))
        self._last_effective_ns = release.effective_ns
        if self._pass_first_ns is None:
            self._pass_first_ns = t_ns
        self._pass_last_ns = t_ns
        self.pass_released += 1
        return release

    def set_rate(self, rate: float, now_ns: int, next_t_ns: int | None = None) -> None:
        """New ``rate`` at steady time ``now_ns``: re-anchor at the current play position.

        ``next_t_ns``: bag time (current pass) of the next message to go out, if one is
        waiting: the position is not moved beyond it when the replay is behind.
        """
        old, self.rate = self.rate, check_rate(rate)
        if self.anchor is None or self.fast:     # fast: no pacing, stamps are bag times
            return
        steady0, bag0, stamp0 = self.anchor.steady_ns, self.anchor.bag_ns, self.anchor.stamp_ns
        position = bag0 + int(round((now_ns - steady0) * old))
        if next_t_ns is not None:
            position = min(position, self.effective_ns(next_t_ns))
        if self._last_effective_ns is not None:
            position = max(position, self._last_effective_ns)
        delta = self._scaled(position - bag0, old)
        self.anchor = Anchor(steady0 + delta, position, stamp0 + delta)

    def next_pass(self) -> None:
        """The current pass ended: the next one is shifted by the record length."""
        if self.loop_length_ns is None:
            if not self.pass_released:
                raise ValueError('next_pass: the first pass played no message, so it has no '
                                 'length to loop over')
            span = self._pass_last_ns - self._pass_first_ns
            period = (span // (self.pass_released - 1) if self.pass_released > 1
                      else SINGLE_MESSAGE_PERIOD_NS)
            self.loop_length_ns = span + max(period, 1)
        self.loops += 1
        self.pass_released = 0
