"""When the terrain publishes which sample (pure Python, no rclpy): the terrain node's pacing.

A :class:`Pacer` is the schedule of one run. The node asks it, at a steady-clock reading
(integer ns) it passes in, which samples to publish now and when to call again
(:meth:`Pacer.tick`), so tests drive it with a fake clock.

Modes:

* ``'realtime'``: sample k is due at ``start_ns + k / rate`` (steady clock) and its stamp is
  ``stamp_origin_ns + k / rate`` (the node clock at the start: the same instant). A call
  returns every sample due at that reading and not yet published, in order, and never one
  that is not due yet. The calls come on a grid of ticks of ``realtime_batch`` samples
  (``wake_ns``: the due time of the next multiple of the batch, also for a run's last,
  partial batch; one in the past means at once), so a sample waits at most one tick (plus
the timer's lateness) before it is sent;
  ``realtime_batch = 1`` sends each sample at its own due time. The node's periodic
  steady-clock timer, started with the run, is that grid.
* ``'fast'``: simulation time; nothing is due by the clock. Each call returns up to
  ``fast_batch`` samples and never more than the flow-control ``credit`` (the samples the
  consumers can take now, composed graph; None: no flow control), and asks to be called
  again ``fast_period_s`` later (0: at once).

Catch-up after a stall (a starved process, a debugger, SIGSTOP) in real time: the overdue
samples are published at the next call, in order, with their own stamps (none skipped, none
re-stamped: the dynamics node sees the stall as lag behind the wall clock, not as a gap), at
most :attr:`Pacer.max_burst` per call (10 ticks' worth, and at least 0.1 s of samples), so
that one callback never floods the subscribers' KEEP_LAST queues; the rest follow at the
next calls, which catch up ``max_burst - realtime_batch`` samples per tick.

End of a run: the call that returns the last sample of a bounded run (``sample_count``)
returns ``wake_ns = None``; :attr:`Pacer.done` is then true. Endless runs
(``sample_count = None``) never end.

The readings: steady time, following the stamps' clock (:class:`ClockFollower`). Real-time
stamps come from the node clock, the system clock; where that clock is stepped or slewed (NTP,
a virtual machine's time sync: +0.5 ms every 0.1 s on the project's machine, 0.5 %), pure
steady pacing would publish every sample off its stamp by the accumulated difference, which
the dynamics node reads as lag behind the wall clock. The node therefore gives the pacer the
steady reading moved by the change of (system clock - steady clock) since the start: samples
go out when the system clock reaches their stamps. A change of more than 0.1 s at once (the
clock set by hand) is not followed: the run goes on in steady time from there. With
use_sim_time the readings are plain steady time (a simulation clock may stand still).

Restart: a stream parameter change starts a new run with a new Pacer from sample 0, whose
stamps continue one sample after the last one published (:func:`stamp_origin_ns`), so
stamps and /clock never go back. :meth:`Pacer.retune` changes the throttle of the current
run from the next call on (the due times stay those of the run's start).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from afv_interfaces.specs import setting
from afv_terrain.run import SettingError, TerrainSettingsBase

MODES = ('realtime', 'fast')
CATCH_UP_TICKS = 10        # a catch-up call publishes at most this many ticks' worth ...
CATCH_UP_MIN_S = 0.1       # ... and at least this much run time of samples
STEP_LIMIT_NS = 100_000_000   # a clock change larger than this at once is not followed


@dataclass(frozen=True)
class Pacing(TerrainSettingsBase):
    """How a run is paced (the terrain node's ``mode`` parameter)."""

    mode: str = setting(MODES[0], "'realtime' (steady timer) or 'fast' (throttled, publishes "
                        '/clock)', choices=MODES)


def check_mode(mode: str) -> str:
    """``mode`` if it is one of MODES, else a SettingError naming it."""
    return Pacing(mode=mode).mode


@dataclass(frozen=True)
class Throttle(TerrainSettingsBase):
    """The throttle settings (terrain node parameters of the same names)."""

    realtime_batch: int = setting(
        1, 'Realtime: samples per tick (tick = batch / rate); 1 = each sample as soon as it '
        'is due (lowest latency), more = less CPU, a sample waits up to batch / rate',
        unit='samples', minimum=1, maximum=1000)
    fast_batch: int = setting(50, 'Fast: samples per tick', unit='samples', minimum=1,
                              maximum=10000)
    fast_period_s: float = setting(
        0.02, 'Fast: tick period (steady s); rate = fast_batch / fast_period_s', unit='s',
        minimum=0.0, maximum=1.0)


@dataclass(frozen=True)
class Tick:
    """The answer of one call: publish samples ``first .. first + count - 1`` now."""

    first: int
    count: int
    wake_ns: int | None      # steady time of the next call; None: the run is complete

    @property
    def indices(self) -> range:
        return range(self.first, self.first + self.count)


def tick_period_s(mode: str, sample_rate_hz: float, throttle: Throttle) -> float:
    """Steady seconds between calls: the node's timer period."""
    if check_mode(mode) == 'fast':
        return throttle.fast_period_s
    return throttle.realtime_batch / sample_rate_hz


def offset_ns(index: int, sample_rate_hz: float) -> int:
    """Time of sample ``index`` after sample 0 (ns): its stamp and due-time offset."""
    return round(index * 1e9 / sample_rate_hz)


def stamp_origin_ns(mode: str, sample_rate_hz: float, last_stamp_ns: int | None,
                    clock_now_ns: int) -> int:
    """Stamp of sample 0 of a new run.

    Fast mode: simulation time from 0. Real time: the node clock's reading at the run's start
    (not below 0). After an earlier run (``last_stamp_ns``), never less than one sample after
    its last stamp, so stamps keep going forward across a restart whatever the clock says (a
    sim-time clock that stands still, a fast run followed by a realtime one).
    """
    origin = 0 if check_mode(mode) == 'fast' else max(0, clock_now_ns)
    if last_stamp_ns is not None:
        origin = max(origin, last_stamp_ns + offset_ns(1, sample_rate_hz))
    return origin


class ClockFollower:
    """Steady readings that follow another clock's small steps and slews (module docstring).

    ``reading(steady_ns, clock_ns)`` is ``steady_ns`` plus the change of ``clock_ns -
    steady_ns`` since the start, leaving out every change of more than ``step_limit_ns``
    between two readings (counted in ``ignored_steps``).
    """

    def __init__(self, steady_ns: int, clock_ns: int, step_limit_ns: int = STEP_LIMIT_NS) -> None:
        self._base = clock_ns - steady_ns      # the offset the run started with
        self._last = self._base
        self.step_limit_ns = step_limit_ns
        self.ignored_steps = 0

    def reading(self, steady_ns: int, clock_ns: int) -> int:
        offset = clock_ns - steady_ns
        if abs(offset - self._last) > self.step_limit_ns:
            self._base += offset - self._last
            self.ignored_steps += 1
        self._last = offset
        return steady_ns + offset - self._base


class Pacer:
    """Which samples of one run to publish at a steady-clock reading, and when to call again."""

    def __init__(self, mode: str, sample_rate_hz: float, sample_count: int | None,
                 throttle: Throttle, start_ns: int, stamp_origin_ns: int = 0) -> None:
        if not (math.isfinite(sample_rate_hz) and sample_rate_hz > 0):
            raise SettingError(f'sample_rate_hz: expected a rate > 0 Hz, got {sample_rate_hz}')
        if sample_count is not None and sample_count < 0:
            raise SettingError(f'sample_count: expected >= 0 or endless, got {sample_count}')
        self.mode = check_mode(mode)
        self.sample_rate_hz = float(sample_rate_hz)
        self.sample_count = sample_count
        self.start_ns = int(start_ns)
        self.stamp_origin_ns = int(stamp_origin_ns)
        self.throttle = throttle
        self._next = 0

    # --- state -------------------------------------------------------------------------
    @property
    def published(self) -> int:
        """Samples of the run returned by the calls so far."""
        return self._next

    @property
    def remaining(self) -> float:
        return math.inf if self.sample_count is None else self.sample_count - self._next

    @property
    def done(self) -> bool:
        return self.remaining <= 0

    @property
    def tick_period_s(self) -> float:
        """Steady seconds between calls: the node's timer period."""
        return tick_period_s(self.mode, self.sample_rate_hz, self.throttle)

    @property
    def max_burst(self) -> int:
        """Samples one call returns at most (real time: the catch-up bound; fast: the batch)."""
        if self.mode == 'fast':
            return self.throttle.fast_batch
        return max(CATCH_UP_TICKS * self.throttle.realtime_batch,
                   math.ceil(CATCH_UP_MIN_S * self.sample_rate_hz))

    def stamp_ns(self, index: int) -> int:
        """Stamp of sample ``index`` of the run."""
        return self.stamp_origin_ns + offset_ns(index, self.sample_rate_hz)

    def due_ns(self, index: int) -> int:
        """Steady time at which sample ``index`` is due (real time)."""
        return self.start_ns + offset_ns(index, self.sample_rate_hz)

    def due_count(self, now_ns: int) -> int:
        """How many samples of the run are due at ``now_ns`` (real time), ignoring the end."""
        elapsed = now_ns - self.start_ns
        if elapsed < 0:
            return 0
        count = int(elapsed * self.sample_rate_hz // 1e9) + 1
        # offset_ns rounds: settle the float estimate on the exact due times
        while count > 0 and offset_ns(count - 1, self.sample_rate_hz) > elapsed:
            count -= 1
        while offset_ns(count, self.sample_rate_hz) <= elapsed:
            count += 1
        return count

    # --- the schedule ------------------------------------------------------------------
    def retune(self, throttle: Throttle) -> None:
        """New throttle settings from the next call on (same run, same due times)."""
        self.throttle = throttle

    def tick(self, now_ns: int, credit: int | None = None) -> Tick:
        """The samples to publish at steady time ``now_ns``; counts them as published.

        ``credit``: fast mode only, how many more samples the consumers can take now.
        """
        first = self._next
        if self.mode == 'fast':
            count = min(self.max_burst, self.remaining)
            if credit is not None:
                count = min(count, max(0, int(credit)))
        else:
            count = min(self.due_count(now_ns) - first, self.max_burst, self.remaining)
        count = max(0, int(count))
        self._next += count
        return Tick(first, count, None if self.done else self._wake_ns(now_ns))

    def _wake_ns(self, now_ns: int) -> int:
        if self.mode == 'fast':
            return now_ns + round(self.throttle.fast_period_s * 1e9)
        # The next batch boundary at or after the next sample: in the past while catching
        # up (call again at once), else the next tick of the grid.
        batch = self.throttle.realtime_batch
        return self.due_ns(-(-self._next // batch) * batch)


class Acknowledgements:
    """Fast-mode flow control across processes: the consumers' acknowledged progress.

    Each consumer (by its node's full name) acknowledges the stamp of the last wheel input it
    has processed (:mod:`afv_interfaces.flow`). The terrain waits for the consumers that
    announced themselves before the current run started, and for those that have
    acknowledged a sample of the current run (a consumer that joins mid-run is waited for
    once it has caught up with the stream; before, it would stall a terrain that no longer
    sends it anything). :meth:`credit` keeps the run at most ``window`` samples ahead of the
    slowest of them. A consumer that is gone (its publisher left the graph) is
    :meth:`drop`-ped, so that a dead consumer never holds the run forever.
    """

    def __init__(self) -> None:
        self.stamps: dict[str, int] = {}        # consumer -> last acknowledged stamp (ns)
        self._waited: set[str] = set()
        self._origin_ns: int | None = None

    def record(self, consumer: str, stamp_ns: int) -> None:
        """``consumer`` has processed the wheel inputs up to ``stamp_ns``."""
        stamp_ns = max(int(stamp_ns), self.stamps.get(consumer, stamp_ns))
        self.stamps[consumer] = stamp_ns
        if self._origin_ns is not None and stamp_ns >= self._origin_ns:
            self._waited.add(consumer)

    def run_started(self, origin_ns: int) -> None:
        """A new run whose first stamp is ``origin_ns``: wait for every consumer known now."""
        self._origin_ns = int(origin_ns)
        self._waited = set(self.stamps)

    def drop(self, consumer: str) -> bool:
        """Stop waiting for ``consumer``; True if it was known."""
        self._waited.discard(consumer)
        return self.stamps.pop(consumer, None) is not None

    @property
    def consumers(self) -> list[str]:
        """Every consumer that announced itself (sorted)."""
        return sorted(self.stamps)

    @property
    def waited(self) -> list[str]:
        """The consumers the current run waits for (sorted)."""
        return sorted(self._waited)

    def processed(self, consumer: str, pacer: Pacer) -> int:
        """Samples of ``pacer``'s run that ``consumer`` has acknowledged (0 .. published)."""
        stamp_ns = self.stamps.get(consumer)
        if stamp_ns is None or stamp_ns < pacer.stamp_origin_ns:
            return 0
        index = round((stamp_ns - pacer.stamp_origin_ns) * pacer.sample_rate_hz / 1e9)
        return min(pacer.published, index + 1)

    def credit(self, pacer: Pacer, window: int) -> int | None:
        """How many more samples the run may publish now: ``window`` minus the samples
        published beyond the slowest waited-for consumer; None when it waits for nobody.
        """
        if not self._waited:
            return None
        slowest = min(self.processed(consumer, pacer) for consumer in self._waited)
        return int(window) - (pacer.published - slowest)
