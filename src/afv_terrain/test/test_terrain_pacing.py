"""The terrain's pacing (afv_terrain.pacing) driven by a fake steady clock: no ROS, no sleeps.

Oracles: due times from exact fractions (k / rate), brute-force counts of the samples due
at a reading, and the run's sample sequence 0..N-1 (nothing skipped, nothing twice).
"""
from fractions import Fraction

import numpy as np
import pytest

from afv_interfaces.specs import fields
from afv_terrain.pacing import (
    CATCH_UP_MIN_S,
    CATCH_UP_TICKS,
    STEP_LIMIT_NS,
    ClockFollower,
    Pacer,
    Throttle,
    stamp_origin_ns,
)
from afv_terrain.run import SettingError

START_NS = 5_000_000_000          # an arbitrary steady-clock reading for the run's start


def exact_due_ns(k: int, rate: float) -> Fraction:
    """t0 + k / rate, exactly."""
    return START_NS + Fraction(k) * 10**9 / Fraction(rate)


def brute_force_due(now_ns: int, rate: float, count: int) -> int:
    """How many of the run's samples are due at ``now_ns`` (to the ns rounding of stamps)."""
    due = _due_table(rate, count)
    return sum(1 for t in due if t <= now_ns)


_TABLES: dict = {}


def _due_table(rate, count):
    if (rate, count) not in _TABLES:
        _TABLES[rate, count] = [exact_due_ns(k, rate) - Fraction(1, 2) for k in range(count)]
    return _TABLES[rate, count]


def realtime(rate=1000.0, count=None, batch=1, origin=0):
    return Pacer('realtime', rate, count, Throttle(realtime_batch=batch), START_NS, origin)


def drive(pacer, readings, credit=None):
    """Call the pacer at every reading; returns [(reading, tick)]."""
    return [(now, pacer.tick(now, credit)) for now in readings]


def published_at(calls):
    """{sample index: reading at which it was returned}, checking no index comes twice."""
    times = {}
    for now, tick in calls:
        for k in tick.indices:
            assert k not in times, f'sample {k} returned twice'
            times[k] = now
    return times


@pytest.mark.parametrize('rate, batch', [(1000.0, 1), (1000.0, 10), (333.3, 1), (7.0, 3),
                                         (10000.0, 4)])
def test_realtime_never_early_and_at_once_when_due(rate, batch):
    count = 400
    pacer = realtime(rate, count, batch)
    rng = np.random.default_rng(1)
    span = int(count / rate * 1e9 * 1.2)
    readings = np.sort(START_NS - 10**6 + rng.integers(0, span, 3000)).tolist()
    # readings exactly at due times, and 1 ns before them: the boundary cases
    readings = sorted(readings + [round(exact_due_ns(k, rate)) + d for k in (0, 1, 57, 399)
                                  for d in (-1, 0)])
    calls = drive(pacer, readings)
    times = published_at(calls)
    assert sorted(times) == list(range(count))
    for k, when in times.items():
        assert when >= exact_due_ns(k, rate) - Fraction(1, 2), k     # never before t0 + k/rate
    published = 0
    for _, tick in calls:
        assert tick.first == published                          # in order, nothing skipped
        published += tick.count
    # every sample due at a reading is out by then (no stall here: nothing is capped)
    due = _due_table(rate, count)
    for now, tick in calls:
        published = tick.first + tick.count
        assert published == count or due[published] > now, now
        assert published == 0 or due[published - 1] <= now, now


def test_driven_by_its_wake_times_a_tick_is_one_batch():
    rate, batch, count = 1000.0, 10, 95
    pacer = realtime(rate, count, batch)
    now, calls = START_NS, []
    while True:
        tick = pacer.tick(now)
        calls.append((now, tick))
        if tick.wake_ns is None:
            break
        assert tick.wake_ns > now
        now = tick.wake_ns
    counts = [tick.count for _, tick in calls]
    # sample 0 at the start, then one batch per tick, the rest at the next tick of the grid
    assert counts == [1] + [10] * 9 + [4]
    assert [now for now, _ in calls[1:]] == [round(exact_due_ns(10 * n, rate))
                                             for n in range(1, 11)]
    times = published_at(calls)
    waits = [times[k] - exact_due_ns(k, rate) for k in range(count)]
    assert max(waits) <= Fraction(batch - 1, 1) * 10**9 / Fraction(rate) + 1
    assert pacer.done and pacer.published == count


def test_batch_of_one_publishes_each_sample_at_its_due_time():
    rate = 1000.0
    pacer = realtime(rate, 50, batch=1)
    now = START_NS
    for k in range(50):
        tick = pacer.tick(now)
        assert (tick.first, tick.count) == (k, 1) and now == round(exact_due_ns(k, rate))
        if tick.wake_ns is None:
            break
        now = tick.wake_ns
    assert k == 49 and pacer.done


@pytest.mark.parametrize('rate, batch, burst', [(1000.0, 1, 100), (1000.0, 10, 100),
                                                (1000.0, 20, 200), (10000.0, 1, 1000),
                                                (50.0, 2, 20)])
def test_catch_up_after_a_stall_publishes_the_overdue_samples_in_order(rate, batch, burst):
    # the bound: 10 ticks' worth, at least 0.1 s of samples
    assert burst == max(CATCH_UP_TICKS * batch, int(np.ceil(CATCH_UP_MIN_S * rate)))
    count = 3000
    pacer = realtime(rate, count, batch)
    assert pacer.max_burst == burst
    period = round(batch * 1e9 / rate)
    calls = drive(pacer, [START_NS + n * period for n in range(20)])
    before = pacer.published
    stall_end = START_NS + 20 * period + round(1.5 * count / rate * 1e9 / 2)   # a long stall
    overdue = brute_force_due(stall_end, rate, count) - before
    assert overdue > burst
    tick = pacer.tick(stall_end)
    calls.append((stall_end, tick))
    assert (tick.first, tick.count) == (before, burst)             # at once, in order, bounded
    assert tick.wake_ns <= stall_end                               # more overdue: call again now
    now = stall_end
    while tick.wake_ns is not None:
        now = max(tick.wake_ns, now + period)                      # a timer ticking on
        tick = pacer.tick(now)
        calls.append((now, tick))
        assert tick.count <= burst
    times = published_at(calls)
    assert sorted(times) == list(range(count))                    # none skipped
    assert all(times[k] >= exact_due_ns(k, rate) - Fraction(1, 2) for k in times)


def test_fast_mode_respects_batch_and_credit():
    period_s = 0.005
    pacer = Pacer('fast', 1000.0, 130, Throttle(fast_batch=50, fast_period_s=period_s), START_NS)
    assert pacer.tick_period_s == period_s
    tick = pacer.tick(START_NS)                                    # no flow control
    assert (tick.first, tick.count) == (0, 50)
    assert tick.wake_ns == START_NS + 5_000_000
    for credit, expected in ((7, 7), (0, 0), (-3, 0), (1000, 50)):
        first = pacer.published
        tick = pacer.tick(START_NS, credit)
        assert (tick.first, tick.count) == (first, expected), credit
    assert pacer.published == 107
    tick = pacer.tick(START_NS, 1000)                              # end of run: the rest
    assert (tick.first, tick.count, tick.wake_ns) == (107, 23, None)
    assert pacer.done
    assert pacer.tick(START_NS).count == 0                         # nothing after the end


def test_fast_mode_is_not_paced_by_the_clock():
    pacer = Pacer('fast', 1000.0, 100, Throttle(fast_batch=40, fast_period_s=0.0), START_NS)
    early = START_NS - 10**12                                      # long before the start
    tick = pacer.tick(early)
    assert tick.count == 40 and tick.wake_ns == early              # period 0: at once


def test_end_of_run_and_endless_runs():
    empty = realtime(count=0)
    tick = empty.tick(START_NS)
    assert (tick.count, tick.wake_ns, empty.done) == (0, None, True)
    endless = realtime(count=None, batch=5)
    now = START_NS
    for _ in range(2000):
        tick = endless.tick(now)
        assert tick.wake_ns is not None
        now = tick.wake_ns
    assert not endless.done and endless.published == 1 + 5 * 1999


def test_retune_keeps_the_due_times():
    rate = 1000.0
    pacer = realtime(rate, 200, batch=10)
    calls = drive(pacer, [START_NS, START_NS + 10_000_000])       # samples 0..10
    pacer.retune(Throttle(realtime_batch=4))
    assert pacer.tick_period_s == pytest.approx(0.004)
    tick = pacer.tick(START_NS + 10_500_000)
    assert tick.count == 0 and tick.wake_ns == START_NS + 12_000_000   # next multiple of 4
    calls.append((START_NS + 10_500_000, tick))
    now = tick.wake_ns
    while tick.wake_ns is not None:
        tick = pacer.tick(now)
        calls.append((now, tick))
        assert tick.count == (2 if tick.first == 11 else 4) or tick.wake_ns is None
        now = tick.wake_ns
    times = published_at(calls)
    assert sorted(times) == list(range(200))
    assert all(times[k] >= exact_due_ns(k, rate) - Fraction(1, 2) for k in times)


def test_stamps_are_the_due_times_from_the_origin():
    rate, origin = 300.0, 1_700_000_000_123_456_789
    pacer = realtime(rate, 100, origin=origin)
    for k in (0, 1, 2, 99):
        assert pacer.stamp_ns(k) - origin == pacer.due_ns(k) - START_NS
        assert abs(pacer.stamp_ns(k) - (origin + Fraction(k) * 10**9 / Fraction(rate))) <= \
            Fraction(1, 2)


def test_a_restart_keeps_stamps_going_forward():
    rate = 1000.0
    assert stamp_origin_ns('fast', rate, None, 123) == 0          # sim time from 0
    assert stamp_origin_ns('fast', rate, 5_000_000, 123) == 6_000_000
    assert stamp_origin_ns('realtime', rate, None, 42_000_000) == 42_000_000
    assert stamp_origin_ns('realtime', rate, 1_000_000, 42_000_000) == 42_000_000
    # a clock that stands still (use_sim_time without /clock) or lags a fast run before:
    # still one sample after the last stamp
    assert stamp_origin_ns('realtime', rate, 49_000_000, 0) == 50_000_000
    assert stamp_origin_ns('realtime', 500.0, 49_000_000, 10) == 51_000_000


def test_throttle_and_mode_are_checked():
    for f in fields(Throttle):
        name, low = f.name, f.spec.minimum - (1 if f.kind is int else 1e-3)
        with pytest.raises(SettingError, match=name):
            Throttle(**{name: type(getattr(Throttle(), name))(low)})
    with pytest.raises(SettingError, match='realtime_batch'):
        Throttle(realtime_batch=2.5)
    with pytest.raises(SettingError, match="mode: expected one of realtime, fast, got 'warp'"):
        Pacer('warp', 1000.0, 10, Throttle(), START_NS)
    with pytest.raises(SettingError, match='sample_rate_hz'):
        Pacer('realtime', 0.0, 10, Throttle(), START_NS)


def stepped_clock(steady_ns: int) -> int:
    """A system clock that a time sync steps +0.5 ms every 100 ms (seen on this machine)."""
    elapsed = steady_ns - START_NS
    return 1_700_000_000_000_000_000 + elapsed + (elapsed // 100_000_000) * 500_000


def test_samples_follow_a_stepped_system_clock():
    """Stamps on the system clock, pacing on steady + the follower: every sample goes out
    once the system clock has reached its stamp, and within one tick of it, all run long.
    """
    rate, count = 1000.0, 3000
    origin = stepped_clock(START_NS)
    pacer = realtime(rate, count, batch=1, origin=origin)
    follower = ClockFollower(START_NS, origin)
    lateness = []
    steady, tick = START_NS, None
    while tick is None or tick.wake_ns is not None:
        tick = pacer.tick(follower.reading(steady, stepped_clock(steady)))
        for k in tick.indices:
            lateness.append(stepped_clock(steady) - pacer.stamp_ns(k))
        steady += 1_000_000            # the steady timer ticks every ms
    assert len(lateness) == count and follower.ignored_steps == 0
    assert min(lateness) >= 0                      # never before its stamp on the clock
    assert max(lateness) <= 1_000_000              # within one tick, also after 3 s
    # without following, the lateness grows with the steps: 15 of them in 3 s
    plain = realtime(rate, count, batch=1, origin=origin)
    done_at = [None] * count
    steady = START_NS
    while not plain.done:
        for k in plain.tick(steady).indices:
            done_at[k] = stepped_clock(steady) - plain.stamp_ns(k)
        steady += 1_000_000
    assert max(done_at) >= 29 * 500_000


def test_a_large_clock_change_is_not_followed():
    follower = ClockFollower(START_NS, 10**18)
    assert follower.reading(START_NS + 10**6, 10**18 + 10**6) == START_NS + 10**6
    hour = 3600 * 10**9
    # the clock set an hour ahead, then back: the readings go on in steady time
    assert follower.reading(START_NS + 2 * 10**6, 10**18 + hour + 2 * 10**6) == \
        START_NS + 2 * 10**6
    assert follower.reading(START_NS + 3 * 10**6, 10**18 + 3 * 10**6 + 400_000) == \
        START_NS + 3 * 10**6
    assert follower.ignored_steps == 2
    # a step just below the limit is followed
    assert follower.reading(START_NS + 4 * 10**6, 10**18 + 4 * 10**6 + 400_000 + STEP_LIMIT_NS) \
        == START_NS + 4 * 10**6 + STEP_LIMIT_NS
