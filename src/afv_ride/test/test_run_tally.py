"""The recorder's account of the terrain's runs (afv_ride.nodes.run_tally): no ROS.

Oracles: the run's definition (announced count, 'done' at the last stamp) and CDR bytes
built by hand (encapsulation + sec + nanosec).
"""
import struct

from afv_data.bags.completeness import COMPLETE, INCOMPLETE, INTERRUPTED

from afv_ride.nodes.run_tally import RunTally, header_stamp_ns

MS = 1_000_000
SEAT = '/dynamics/seat/imu'


def test_header_stamp_of_cdr_bytes_both_endiannesses():
    assert header_stamp_ns(b'\x00\x01\x00\x00' + struct.pack('<iI', 3, 250) + b'x') == \
        3_000_000_250
    assert header_stamp_ns(b'\x00\x00\x00\x00' + struct.pack('>iI', 1, 2)) == 1_000_000_002
    assert header_stamp_ns(b'\x00\x01\x00') is None
    assert header_stamp_ns(b'\x00\x02\x00\x00' + bytes(8)) is None     # not plain CDR


def _run(tally, n, start_ms=0, written=None, seat_until=None, done=True):
    tally.started(start_ms * MS, n)
    for k in range(n if written is None else written):
        tally.wheel_input((start_ms + k) * MS)
    if seat_until is not None:
        tally.follower(SEAT, (start_ms + seat_until) * MS)
    if done:
        tally.done((start_ms + n - 1) * MS)


def test_a_run_recorded_to_its_end_is_complete():
    tally = RunTally()
    assert tally.mark(None)['completeness'] == COMPLETE and not tally.recorded([])
    _run(tally, 100)
    for k in range(99):
        tally.follower(SEAT, k * MS)
    assert not tally.recorded([SEAT])               # the last seat acceleration is missing
    tally.follower(SEAT, 99 * MS)
    assert tally.recorded([SEAT])
    assert tally.mark('SIGINT') == {'samples_written': '100', 'samples_expected': '100',
                                    'completeness': COMPLETE}


def test_a_run_stopped_mid_way_is_interrupted_by_the_signal():
    tally = RunTally()
    _run(tally, 100, written=40, done=False)
    assert tally.mark('SIGINT') == {'samples_written': '40', 'samples_expected': '100',
                                    'completeness': INTERRUPTED, 'interrupted_by': 'SIGINT'}
    assert tally.mark(None)['interrupted_by'] == 'close'


def test_a_run_that_ended_with_samples_lost_is_incomplete():
    tally = RunTally()
    _run(tally, 100, written=90)
    tally.wheel_input(99 * MS)       # its last one came: it ended, 9 are lost
    assert tally.recorded([])
    assert tally.mark(None)['completeness'] == INCOMPLETE


def test_a_run_whose_dynamics_outputs_are_short_is_incomplete():
    tally = RunTally()
    _run(tally, 10)
    for k in range(7):          # the dynamics node died after 7 samples
        tally.follower(SEAT, k * MS)
    assert tally.mark(None)['completeness'] == INCOMPLETE
    for k in range(7, 10):
        tally.follower(SEAT, k * MS)
    assert tally.mark(None)['completeness'] == COMPLETE


def test_runs_are_counted_apart_and_the_status_twice_is_once():
    tally = RunTally()
    _run(tally, 50)
    tally.started(0, 50)             # the latched 'started' again
    _run(tally, 30, start_ms=50)
    assert [(r.written, r.announced) for r in tally.runs] == [(50, 50), (30, 30)]
    assert tally.mark(None)['samples_expected'] == '80'


def test_a_run_whose_expected_outputs_never_reached_the_bag_is_incomplete():
    """A consumer that publishes the seat acceleration took part (the recorder heard of it):
    with none of its messages recorded, the bag is incomplete, not complete.
    """
    tally = RunTally()
    _run(tally, 100)
    assert tally.mark(None)['completeness'] == COMPLETE        # nothing said of a dynamics node
    tally.expected.add(SEAT)
    assert tally.mark(None)['completeness'] == INCOMPLETE
    whole = RunTally()
    whole.expected.add(SEAT)
    whole.started(0, 3)
    for k in range(3):
        whole.wheel_input(k * MS)
        whole.follower(SEAT, k * MS)
    whole.done(2 * MS)
    assert whole.mark(None)['completeness'] == COMPLETE
