"""DAQ replay node in-process: exact bytes in order, /clock in fast mode, errors keep it alive."""
from __future__ import annotations

import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu

from afv_dynamics import topics
from afv_dynamics.nodes.testing import executor_with, ros_context, spin_until
from afv_ride.bags import BagWriter, read_messages
from afv_ride.bags.messages import imu_bytes
from afv_ride.nodes.daq_replay_node import DaqReplayNode

T0 = 1_700_000_000_000_000_000
N = 60


@pytest.fixture
def bag(tmp_path):
    path = tmp_path / 'daq'
    with BagWriter(path, custom_data={'sensor': 'test'}) as writer:
        writer.add_topic(topics.DAQ_IMU, 'sensor_msgs/msg/Imu')
        for i in range(N):
            stamp = T0 + i * 1_000_000                          # 1 kHz
            writer.write(topics.DAQ_IMU, stamp, imu_bytes(stamp, 0.1 * i, 'crew_seat'))
    return path


class Listener(Node):
    def __init__(self, **kwargs):
        super().__init__('listener', **kwargs)
        self.raw, self.clock, self.status = [], [], []
        self.create_subscription(Imu, topics.DAQ_IMU, self.raw.append,
                                 topics.SIMULATION_CHAIN, raw=True)
        # deep history: the test wants every /clock message of a burst, not only the latest
        self.create_subscription(Clock, topics.CLOCK, self.clock.append, topics.SIMULATION_CHAIN)
        self.create_subscription(DiagnosticArray, topics.DAQ_STATUS, self.status.append,
                                 topics.STATUS)


def _replay(ctx, bag, **params):
    overrides = [Parameter('bag_path', value=str(bag)), Parameter('wait_for_subscribers', value=1)]
    overrides += [Parameter(k, value=v) for k, v in params.items()]
    return DaqReplayNode(context=ctx, parameter_overrides=overrides)


@pytest.mark.parametrize('params', [{'fast': True}, {'rate': 20.0}], ids=['fast', 'rate20'])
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


@pytest.mark.parametrize('damage', ['missing', 'truncated', 'not_a_bag'])
def test_bad_bag_reports_error_and_node_stays_alive(tmp_path, bag, damage):
    if damage == 'missing':
        path = tmp_path / 'no_such_bag'
    elif damage == 'truncated':
        (bag / 'metadata.yaml').unlink()
        path = bag
    else:
        path = tmp_path / 'plain.txt'
        path.write_text('not a bag')
    with ros_context() as ctx:
        listener = Listener(context=ctx)
        replay = DaqReplayNode(context=ctx, parameter_overrides=[
            Parameter('bag_path', value=str(path))])
        assert replay.done and str(path) in replay.error
        with executor_with(ctx, listener, replay) as ex:
            # the status is re-published by nothing else; publish again once matched
            assert spin_until(ex, lambda: replay._status_pub.get_subscription_count() > 0, 10)
            replay._publish_status()
            assert spin_until(ex, lambda: len(listener.status) > 0, timeout=10.0)
            status = listener.status[-1].status[0]
            assert status.level == DiagnosticStatus.ERROR and str(path) in status.message
            ex.spin_once(timeout_sec=0.05)                 # still spinning, nothing raised
            assert ctx.ok()
            result = replay.set_parameters([Parameter('rate', value=2.0)])[0]
            assert result.successful                       # still answers parameter calls
