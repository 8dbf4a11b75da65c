"""The DAQ replay timing, driven with a fake clock (no rclpy, no timing).

Oracles are worked out by hand from the rules in the module docstring: a bag at 1 kHz, the
steady clock and the graph clock set by the test.
"""
from __future__ import annotations

import pytest
from afv_data.daq.errors import DaqError
from afv_data.daq.replay_schedule import (
    SINGLE_MESSAGE_PERIOD_NS,
    ReplaySchedule,
)

MS = 1_000_000
T0 = 1_700_000_000_000_000_000      # bag time of the first message
BAG = [T0 + i * MS for i in range(20)]
STEADY0 = 5_000 * MS                # steady reading at play start
CLOCK0 = 1_800_000_000_000_000_000  # graph clock at play start


def _play(schedule: ReplaySchedule, times: list[int], now_ns: int, clock_ns: int = 0,
          start: int = 0) -> tuple[list, int]:
    """One timer call: the releases from ``times[start:]`` and the index of the next message."""
    schedule.start_tick(now_ns, clock_ns)
    out = []
    i = start
    while i < len(times):
        release = schedule.take(times[i])
        if release is None:
            break
        out.append(release)
        i += 1
    return out, i


def test_anchor_first_message_at_once_then_on_the_bag_spacing():
    schedule = ReplaySchedule(rate=1.0)
    out, i = _play(schedule, BAG, STEADY0, CLOCK0)
    assert [(r.effective_ns, r.stamp_ns) for r in out] == [(T0, CLOCK0)]   # at once, clock now
    # 2.5 ms later: messages 1 and 2 are due (at +1 and +2 ms), message 3 (+3 ms) is not
    out, i = _play(schedule, BAG, STEADY0 + 2.5 * MS, CLOCK0 + 999, start=i)
    assert [r.stamp_ns for r in out] == [CLOCK0 + MS, CLOCK0 + 2 * MS]      # not the clock now
    assert i == 3
    assert schedule.due_ns(BAG[3]) == STEADY0 + 3 * MS
    # exactly at its due time it goes out
    out, i = _play(schedule, BAG, STEADY0 + 3 * MS, start=i)
    assert [r.stamp_ns for r in out] == [CLOCK0 + 3 * MS] and i == 4


@pytest.mark.parametrize('rate', [0.5, 4.0])
def test_rate_divides_due_times_and_stamp_spacing(rate):
    schedule = ReplaySchedule(rate=rate)
    _, i = _play(schedule, BAG, STEADY0, CLOCK0)
    end = STEADY0 + int(19 * MS / rate)
    out, i = _play(schedule, BAG, end - 1, start=i)          # one ns before the last is due
    assert i == 19
    out, i = _play(schedule, BAG, end, start=i)
    assert i == 20 and out[-1].stamp_ns == CLOCK0 + int(19 * MS / rate)
    assert [schedule.due_ns(t) for t in BAG] == [STEADY0 + int(k * MS / rate) for k in range(20)]


def test_rate_change_mid_replay_keeps_the_stream_continuous():
    """Rate 1 -> 2 at 10.5 ms after the start: the mapping bag time -> stamp is continuous at
    the play position 10.5 ms of bag time, then runs at half the spacing.
    """
    schedule = ReplaySchedule(rate=1.0)
    _, i = _play(schedule, BAG, STEADY0, CLOCK0)
    _, i = _play(schedule, BAG, STEADY0 + 10.5 * MS, start=i)
    assert i == 11                                           # messages 0..10 out
    schedule.set_rate(2.0, STEADY0 + 10.5 * MS, next_t_ns=BAG[i])
    position = 10.5 * MS
    for k in range(11, 20):
        offset = position + (k * MS - position) / 2.0
        assert schedule.due_ns(BAG[k]) == STEADY0 + round(offset)
        assert schedule.stamp_ns(BAG[k]) == CLOCK0 + round(offset)
    out, i = _play(schedule, BAG, STEADY0 + 15 * MS, start=i)
    stamps = [r.stamp_ns - CLOCK0 for r in out]
    assert stamps == [round(position + (k * MS - position) / 2.0) for k in range(11, i)]
    assert i == 20            # the last is due at 10.5 + 8.5 / 2 = 14.75 ms
    assert schedule.rate == 2.0


def test_rate_change_while_behind_does_not_skip_the_waiting_message():
    """The replay is 5 ms behind (a stall) when the rate changes: the new anchor is at the
    waiting message, not at the play position the clock says, so no stamp jumps.
    """
    schedule = ReplaySchedule(rate=1.0)
    _, i = _play(schedule, BAG, STEADY0, CLOCK0)
    _, i = _play(schedule, BAG, STEADY0 + 2 * MS, start=i)
    assert i == 3
    schedule.set_rate(2.0, STEADY0 + 8 * MS, next_t_ns=BAG[i])    # 5 ms late, message 3 waits
    assert schedule.anchor.bag_ns == BAG[3]
    assert schedule.stamp_ns(BAG[3]) == CLOCK0 + 3 * MS
    assert schedule.stamp_ns(BAG[5]) == CLOCK0 + 3 * MS + MS        # 2 ms of bag at 2x


def test_rate_change_before_the_last_message_out_is_clamped_to_it():
    """A change right after the start (before the clock reached the last message out):
    stamps never go back.
    """
    schedule = ReplaySchedule(rate=1.0)
    _, i = _play(schedule, BAG, STEADY0, CLOCK0)
    schedule.set_rate(3.0, STEADY0 - 7 * MS, next_t_ns=BAG[i])      # a reading before start
    assert schedule.anchor.bag_ns == BAG[0]
    assert schedule.stamp_ns(BAG[1]) == CLOCK0 + round(MS / 3.0)


def test_loop_shifts_by_the_record_length():
    """Pass k is shifted by span + one mean period (20 ms here) in fast mode and real time."""
    fast = ReplaySchedule(fast=True, max_per_tick=1000)
    got = []
    for _ in range(3):
        out, _ = _play(fast, BAG, 0)
        got += [(r.effective_ns, r.stamp_ns) for r in out]
        fast.next_pass()
    expected = [T0 + k * 20 * MS + j * MS for k in range(3) for j in range(20)]
    assert got == list(zip(expected, expected, strict=True))
    assert fast.loop_length_ns == 20 * MS and fast.loops == 3

    real = ReplaySchedule(rate=2.0)
    first, i = _play(real, BAG, STEADY0, CLOCK0)
    rest, i = _play(real, BAG, STEADY0 + 10 * MS, start=i)
    assert i == 20 and rest[-1].stamp_ns == CLOCK0 + round(9.5 * MS)
    real.next_pass()
    assert real.pass_released == 0
    # first message of pass 1: one period (1 ms of bag, 0.5 ms at 2x) after the last one
    assert real.due_ns(BAG[0]) == STEADY0 + 10 * MS
    out, _ = _play(real, BAG, STEADY0 + 10 * MS, start=0)
    assert [r.stamp_ns for r in out] == [CLOCK0 + 10 * MS]
    assert out[0].effective_ns == T0 + 20 * MS


def test_loop_of_a_single_message_uses_one_second():
    schedule = ReplaySchedule(fast=True)
    out, _ = _play(schedule, [T0], 0)
    schedule.next_pass()
    out2, _ = _play(schedule, [T0], 0)
    assert out2[0].effective_ns - out[0].effective_ns == SINGLE_MESSAGE_PERIOD_NS


def test_next_pass_without_a_message_is_refused():
    with pytest.raises(ValueError, match='no message'):
        ReplaySchedule().next_pass()


def test_catch_up_after_a_stall_keeps_the_stamps_and_the_order():
    """1 s stall at 1 kHz: every overdue message goes out, in order, with its own stamp, at
    most max_per_tick per call.
    """
    times = [T0 + i * MS for i in range(2000)]
    schedule = ReplaySchedule(rate=1.0, max_per_tick=300)
    _, i = _play(schedule, times, STEADY0, CLOCK0)
    stall_end = STEADY0 + 1000 * MS                 # messages 1..1000 are overdue
    calls = []
    while i <= 1000:
        out, i = _play(schedule, times, stall_end + len(calls), start=i)
        calls.append(out)
    assert [len(c) for c in calls] == [300, 300, 300, 100]
    stamps = [r.stamp_ns for c in calls for r in c]
    assert stamps == [CLOCK0 + k * MS for k in range(1, 1001)]
    # and nothing beyond what is due
    out, i = _play(schedule, times, stall_end + 10, start=i)
    assert out == [] and i == 1001


def test_fast_mode_is_batched_not_paced():
    schedule = ReplaySchedule(fast=True, max_per_tick=7)
    out, i = _play(schedule, BAG, 0)
    assert i == 7 and [r.stamp_ns for r in out] == BAG[:7]
    schedule.set_rate(5.0, 10 * MS, BAG[i])            # no effect on fast stamps
    out, i = _play(schedule, BAG, 0, start=i)
    assert [r.stamp_ns for r in out] == BAG[7:14]


def test_start_offset_skips_and_anchors_on_the_first_played_message():
    schedule = ReplaySchedule(rate=1.0, first_ns=T0 + 5 * MS)
    played = [t for t in BAG if schedule.in_play(t)]
    assert played == BAG[5:]
    out, i = _play(schedule, played, STEADY0, CLOCK0)
    assert [r.stamp_ns for r in out] == [CLOCK0]        # the first played message: at once
    assert schedule.due_ns(played[1]) == STEADY0 + MS
    # loop length is that of the played part: 14 ms span + 1 ms
    _, i = _play(schedule, played, STEADY0 + 100 * MS, start=i)
    schedule.next_pass()
    assert schedule.loop_length_ns == 15 * MS


@pytest.mark.parametrize('rate', [0.0, -1.0, float('nan'), float('inf')])
def test_bad_rate_is_refused(rate):
    with pytest.raises(DaqError, match='rate') as info:
        ReplaySchedule(rate=rate)
    assert isinstance(info.value, DaqError)
    schedule = ReplaySchedule(rate=1.0)
    with pytest.raises(DaqError):
        schedule.set_rate(rate, 0)
    assert schedule.rate == 1.0
