"""DAQ replay node in-process: exact bytes in order, /clock in fast mode, errors keep it alive."""
from __future__ import annotations

import struct
import time

import pytest
from afv_data.bags import BagError, BagWriter, read_messages
from afv_data.bags.messages import imu_bytes
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu

from afv_interfaces import names
from afv_interfaces.names import absolute
from afv_interfaces.qos import SIMULATION_CHAIN, STATUS
from afv_interfaces.testing import executor_with, ros_context, spin_until
from afv_ride.nodes.daq_replay_node import DaqReplayNode

T0 = 1_700_000_000_000_000_000
N = 60


@pytest.fixture
def bag(tmp_path):
    path = tmp_path / 'daq'
    # plain chunks: the damage tests find a message's bytes in the file
    with BagWriter(path, custom_data={'sensor': 'test'}, compression='none') as writer:
        writer.add_topic(absolute(names.DAQ_IMU), 'sensor_msgs/msg/Imu')
        for i in range(N):
            stamp = T0 + i * 1_000_000                          # 1 kHz
            writer.write(absolute(names.DAQ_IMU), stamp, imu_bytes(stamp, 0.1 * i, 'crew_seat'))
    return path


class Listener(Node):
    def __init__(self, **kwargs):
        super().__init__('listener', **kwargs)
        self.raw, self.clock, self.status = [], [], []
        self.received_steady_ns, self.received_system_ns = [], []
        self.create_subscription(Imu, absolute(names.DAQ_IMU), self._on_imu,
                                 SIMULATION_CHAIN, raw=True)
        # deep history: the test wants every /clock message of a burst, not only the latest
        self.create_subscription(Clock, absolute(names.CLOCK), self.clock.append, SIMULATION_CHAIN)
        self.create_subscription(DiagnosticArray, absolute(names.DAQ_STATUS), self.status.append,
                                 STATUS)

    def _on_imu(self, raw):
        self.received_steady_ns.append(time.monotonic_ns())
        self.received_system_ns.append(time.time_ns())
        self.raw.append(raw)


def _replay(ctx, bag, **params):
    overrides = [Parameter('bag_path', value=str(bag)), Parameter('wait_for_subscribers', value=1)]
    overrides += [Parameter(k, value=v) for k, v in params.items()]
    return DaqReplayNode(context=ctx, parameter_overrides=overrides)


@pytest.mark.parametrize('params', [{'fast': True}, {'playback_rate': 20.0}],
                         ids=['fast', 'rate20'])
def test_replay_publishes_exact_bytes_in_order(bag, params):
    expected = [raw for *_, raw in read_messages(bag)]
    with ros_context() as ctx:
        listener = Listener(context=ctx)
        replay = _replay(ctx, bag, **params)
        with executor_with(ctx, listener, replay) as ex:
            assert spin_until(ex, lambda: replay.done and len(listener.raw) >= N, timeout=20.0)
            assert spin_until(ex, lambda: any(
                s.status[0].message == 'end of file' for s in listener.status), timeout=5.0)
            assert replay.error is None
            if params.get('fast'):
                assert spin_until(ex, lambda: len(listener.clock) >= N, timeout=5.0)
        assert listener.raw == expected                  # byte for byte, in order
        if params.get('fast'):
            # clock owner: one /clock per message, carrying the bag time of each
            stamps = [c.clock.sec * 10**9 + c.clock.nanosec for c in listener.clock]
            assert stamps == [T0 + i * 1_000_000 for i in range(N)]
        else:
            assert listener.clock == []
        eof = [s.status[0] for s in listener.status if s.status[0].message == 'end of file'][-1]
        values = {kv.key: kv.value for kv in eof.values}
        assert eof.level == DiagnosticStatus.OK
        assert values['published'] == str(N) and values['end_of_file'] == 'true'


def test_start_offset_and_restamp(bag):
    with ros_context() as ctx:
        listener = Listener(context=ctx)
        replay = _replay(ctx, bag, fast=True, restamp=True, start_offset_s=0.010)
        with executor_with(ctx, listener, replay) as ex:
            assert spin_until(ex, lambda: replay.done and len(listener.raw) >= N - 10
                              and len(listener.clock) >= N - 10, timeout=20)
    msgs = [deserialize_message(raw, Imu) for raw in listener.raw]
    assert len(msgs) == N - 10
    assert [m.linear_acceleration.z for m in msgs] == [0.1 * i for i in range(10, N)]
    # restamped in fast mode = the /clock value published with the message
    assert [m.header.stamp for m in msgs] == [c.clock for c in listener.clock]


def _stamp_ns(raw: bytes) -> int:
    stamp = deserialize_message(raw, Imu).header.stamp
    return stamp.sec * 10**9 + stamp.nanosec


def _clock_ns(listener) -> list[int]:
    return [c.clock.sec * 10**9 + c.clock.nanosec for c in listener.clock]


def _bag_times(bag) -> list[int]:
    return [t for _, _, t, _ in read_messages(bag)]


def _assert_error_reported_and_alive(ex, ctx, listener, replay, *fragments):
    """The replay reports ERROR naming ``fragments`` on /daq/status and keeps working."""
    assert replay.done and replay.error is not None
    for fragment in fragments:
        assert fragment in replay.error
    # the status is re-published by nothing else; publish again once matched
    assert spin_until(ex, lambda: replay._status_pub.get_subscription_count() > 0, 10)
    replay._publish_status()
    assert spin_until(ex, lambda: any(s.status[0].level == DiagnosticStatus.ERROR
                                      for s in listener.status), timeout=10.0)
    status = [s.status[0] for s in listener.status
              if s.status[0].level == DiagnosticStatus.ERROR][-1]
    for fragment in fragments:
        assert fragment in status.message
    for _ in range(5):
        ex.spin_once(timeout_sec=0.02)                     # still spinning, nothing raised
    assert ctx.ok()
    result = replay.set_parameters([Parameter('playback_rate', value=2.0)])[0]
    assert result.successful                               # still answers parameter calls


@pytest.mark.parametrize('damage', ['missing', 'no_metadata', 'mcap_cut', 'not_a_bag'])
def test_bad_bag_is_refused_at_start(tmp_path, bag, damage):
    """A bag that cannot be played is a refused start parameter (the executable prints one
    line and exits 2: tests/test_cli.py), not a node that starts to report an error.
    """
    if damage == 'missing':
        path = tmp_path / 'no_such_bag'
    elif damage == 'no_metadata':
        (bag / 'metadata.yaml').unlink()
        path = bag
    elif damage == 'mcap_cut':
        # writer killed mid-recording: the file ends in the middle of its message data
        # (metadata.yaml still there)
        mcap, = bag.glob('*.mcap')
        data = mcap.read_bytes()
        cut = data.index(imu_bytes(T0 + N // 2 * 1_000_000, 0.1 * (N // 2), 'crew_seat')) + 100
        mcap.write_bytes(data[:cut])
        assert (bag / 'metadata.yaml').exists()
        path = bag
    else:
        path = tmp_path / 'plain.txt'
        path.write_text('not a bag')
    with ros_context() as ctx:
        listener = Listener(context=ctx)
        with pytest.raises(BagError) as refused:
            DaqReplayNode(context=ctx, parameter_overrides=[
                Parameter('bag_path', value=str(path))])
        assert str(path) in str(refused.value) and '\n' not in str(refused.value)
        assert not listener.get_publishers_info_by_topic(absolute(names.DAQ_IMU))


def test_bag_corrupt_mid_data_fails_while_playing_and_node_stays_alive(tmp_path):
    """Summary and footer intact, a record in the middle of the data broken: the failure
    comes while playing, after the messages before it went out unchanged.
    """
    path = tmp_path / 'corrupt'
    # several chunks, plain (the message's bytes are found in the file; damaged zstd chunks:
    # test_bag_compression.py)
    with BagWriter(path, chunk_size_bytes=2048, compression='none') as writer:
        writer.add_topic(absolute(names.DAQ_IMU), 'sensor_msgs/msg/Imu')
        for i in range(N):
            stamp = T0 + i * 1_000_000
            writer.write(absolute(names.DAQ_IMU), stamp, imu_bytes(stamp, 0.1 * i, 'crew_seat'))
    expected = [raw for *_, raw in read_messages(path)]
    mcap, = path.glob('*.mcap')
    data = bytearray(mcap.read_bytes())
    # MCAP Message record: opcode u8, length u64, channel u16, sequence u32, log_time u64,
    # publish_time u64, data. Claim a length far beyond the chunk for message 40.
    offset = bytes(data).index(expected[40]) - (8 + 2 + 4 + 8 + 8)
    data[offset:offset + 8] = struct.pack('<Q', 10**6)
    mcap.write_bytes(bytes(data))
    with ros_context() as ctx:
        listener = Listener(context=ctx)
        replay = _replay(ctx, path, fast=True)
        with executor_with(ctx, listener, replay) as ex:
            assert spin_until(ex, lambda: replay.done, timeout=20.0)
            assert spin_until(ex, lambda: len(listener.raw) >= replay.published, timeout=5.0)
            assert 0 < replay.published < N
            assert listener.raw == expected[:replay.published]     # unchanged up to the break
            _assert_error_reported_and_alive(ex, ctx, listener, replay, str(path))


def test_wrong_message_type_on_daq_topic(tmp_path):
    from afv_data.bags.messages import string_bytes
    path = tmp_path / 'wrong_type'
    with BagWriter(path) as writer:
        writer.add_topic(absolute(names.DAQ_IMU), 'std_msgs/msg/String')
        for i in range(5):
            writer.write(absolute(names.DAQ_IMU), T0 + i * 1_000_000, string_bytes(f'sample {i}'))
    with ros_context() as ctx:
        listener = Listener(context=ctx)
        with pytest.raises(BagError) as refused:       # refused at start
            _replay(ctx, path, fast=True)
        for fragment in (str(path), absolute(names.DAQ_IMU), 'std_msgs/msg/String',
                         'sensor_msgs/msg/Imu'):
            assert fragment in str(refused.value)
        # nothing was advertised with the wrong type
        assert all(info.topic_type != 'std_msgs/msg/String'
                   for info in listener.get_publishers_info_by_topic(absolute(names.DAQ_IMU)))


@pytest.mark.parametrize('rate', [1.0, 20.0])
def test_realtime_restamp_keeps_the_bag_spacing(bag, rate):
    """Real-time restamp: stamp = node clock at play start + (t_bag - t_first) / rate, exactly,
    although the messages go out in batches on the 2 ms timer.
    """
    times = _bag_times(bag)
    with ros_context() as ctx:
        listener = Listener(context=ctx)
        replay = _replay(ctx, bag, playback_rate=rate, restamp=True)
        before_ns = time.time_ns()          # the node clock is the system clock (no sim time)
        with executor_with(ctx, listener, replay) as ex:
            assert spin_until(ex, lambda: replay.done and len(listener.raw) >= N, timeout=20.0)
        assert replay.error is None
    stamps = [_stamp_ns(raw) for raw in listener.raw]
    assert len(stamps) == N
    for i in range(1, N):
        assert abs((stamps[i] - stamps[i - 1]) - (times[i] - times[i - 1]) / rate) <= 1
    assert abs((stamps[-1] - stamps[0]) - (times[-1] - times[0]) / rate) <= 1
    # the first stamp is the node clock when the first message went out
    assert before_ns <= stamps[0] <= listener.received_system_ns[0]
    # everything but the stamp is unchanged
    originals = [deserialize_message(raw, Imu) for *_, raw in read_messages(bag)]
    for got, want in zip((deserialize_message(raw, Imu) for raw in listener.raw), originals,
                         strict=True):
        assert got.linear_acceleration.z == want.linear_acceleration.z
        assert got.header.frame_id == want.header.frame_id


def test_rate_factor_paces_the_publishing(bag):
    """Rate 0.25: message i is not published before start + (t_i - t_0) / 0.25 (a lower bound
    every message must meet, however loaded the machine). No upper bound: how late the
    messages come depends on the load, not on the code.
    """
    rate = 0.25
    times = _bag_times(bag)
    with ros_context() as ctx:
        listener = Listener(context=ctx)
        replay = _replay(ctx, bag, playback_rate=rate)
        with executor_with(ctx, listener, replay) as ex:
            start_ns = time.monotonic_ns()
            assert spin_until(ex, lambda: replay.done and len(listener.raw) >= N, timeout=30.0)
        assert replay.error is None
    assert listener.raw == [raw for *_, raw in read_messages(bag)]
    for received, t in zip(listener.received_steady_ns, times, strict=True):
        assert received - start_ns >= (t - times[0]) / rate
    total_s = (listener.received_steady_ns[-1] - start_ns) * 1e-9
    nominal_s = (times[-1] - times[0]) * 1e-9 / rate              # 0.236 s
    assert total_s >= nominal_s


def test_rate_change_while_playing_keeps_stamps_continuous(bag):
    times = _bag_times(bag)
    period = times[1] - times[0]
    with ros_context() as ctx:
        listener = Listener(context=ctx)
        replay = _replay(ctx, bag, playback_rate=0.5, restamp=True)
        with executor_with(ctx, listener, replay) as ex:
            assert spin_until(ex, lambda: len(listener.raw) >= 15, timeout=20.0)
            assert replay.set_parameters([Parameter('playback_rate', value=50.0)])[0].successful
            assert spin_until(ex, lambda: replay.done and len(listener.raw) >= N, timeout=20.0)
    stamps = [_stamp_ns(raw) for raw in listener.raw]
    assert len(stamps) == N
    steps = [b - a for a, b in zip(stamps, stamps[1:], strict=False)]
    slow, fast = period / 0.5, period / 50.0
    assert all(s > 0 for s in steps)
    # [slow] * a + [one step in between] + [fast] * b
    first_fast = next(i for i, s in enumerate(steps) if abs(s - fast) <= 1)
    assert first_fast >= 14
    assert all(abs(s - slow) <= 1 for s in steps[:first_fast - 1])
    assert fast - 1 <= steps[first_fast - 1] <= slow + 1
    assert all(abs(s - fast) <= 1 for s in steps[first_fast:])


def _loop_three_times(ex, replay):
    """Let the replay loop twice, then switch ``loop`` off: three passes in all."""
    assert spin_until(ex, lambda: replay.loops >= 2 or replay.done, timeout=20.0)
    assert replay.loops == 2 and not replay.done
    assert replay.set_parameters([Parameter('loop', value=False)])[0].successful
    assert spin_until(ex, lambda: replay.done, timeout=20.0)


@pytest.mark.parametrize('restamp', [True, False], ids=['restamp', 'recorded_stamps'])
def test_fast_loop_clock_keeps_increasing(bag, restamp):
    times = _bag_times(bag)
    raws = [raw for *_, raw in read_messages(bag)]
    loop_ns = (times[-1] - times[0]) + (times[-1] - times[0]) // (N - 1)   # span + one period
    expected_clock = [t + k * loop_ns for k in range(3) for t in times]
    with ros_context() as ctx:
        listener = Listener(context=ctx)
        replay = _replay(ctx, bag, fast=True, loop=True, restamp=restamp)
        with executor_with(ctx, listener, replay) as ex:
            _loop_three_times(ex, replay)
            assert spin_until(ex, lambda: len(listener.raw) >= 3 * N
                              and len(listener.clock) >= 3 * N, timeout=10.0)
        assert replay.error is None and replay.published == 3 * N
    clock = _clock_ns(listener)
    assert clock == expected_clock
    assert all(b > a for a, b in zip(clock, clock[1:], strict=False))   # strictly increasing
    assert clock[N] - clock[N - 1] == times[1] - times[0]               # seam: one period
    if restamp:
        assert [_stamp_ns(raw) for raw in listener.raw] == expected_clock
    else:
        assert listener.raw == raws * 3              # recorded stamps repeat, bytes unchanged


def test_realtime_loop_restamp_spacing_across_the_seam(bag):
    rate = 20.0
    times = _bag_times(bag)
    with ros_context() as ctx:
        listener = Listener(context=ctx)
        replay = _replay(ctx, bag, playback_rate=rate, loop=True, restamp=True)
        with executor_with(ctx, listener, replay) as ex:
            _loop_three_times(ex, replay)
            assert spin_until(ex, lambda: len(listener.raw) >= 3 * N, timeout=10.0)
        assert replay.error is None
    stamps = [_stamp_ns(raw) for raw in listener.raw]
    assert len(stamps) == 3 * N
    bag_steps = [b - a for a, b in zip(times, times[1:], strict=False)]
    period = (times[-1] - times[0]) // (N - 1)
    expected_steps = bag_steps + [period] + bag_steps + [period] + bag_steps
    for got, want in zip((b - a for a, b in zip(stamps, stamps[1:], strict=False)),
                         expected_steps, strict=True):
        assert abs(got - want / rate) <= 1
    # and the values repeat pass by pass
    values = [deserialize_message(raw, Imu).linear_acceleration.z for raw in listener.raw]
    assert values == [0.1 * i for i in range(N)] * 3
