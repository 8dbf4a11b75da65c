"""DAQ replay (node and `afv-ride daq replay`) of bags written the way rosbag2 writes them.

Bags from :mod:`afv_data.bags.testing`: `ros2 bag record -a` bags (/rosout,
/parameter_events beside the data; metadata version 4), split bags with many messages
sharing one receive time, a topic whose type is not installed. The expectation is the
generator's record of what it wrote, per topic and in the bag's order.
"""
from __future__ import annotations

import json
import struct

import pytest
from afv_data.bags.messages import IMU_TYPE, imu_bytes
from afv_data.bags.testing import (
    PARAMETER_EVENTS_TOPIC,
    ROSOUT_TOPIC,
    Rosbag2Topic,
    record_all_bag,
    write_rosbag2_bag,
)
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rcl_interfaces.msg import Log, ParameterEvent
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu

from afv_interfaces import names
from afv_interfaces.qos import CLOCK_QOS, SIMULATION_CHAIN, STATUS
from afv_interfaces.testing import executor_with, ros_context, spin_until
from afv_ride.cli.main import main
from afv_ride.nodes import daq_replay_node
from afv_ride.nodes.daq_replay_node import BagError, DaqReplayNode

T0 = 1_700_000_000_000_000_000
IMU_TOPIC = '/vehicle/seat/imu'
IMU = Rosbag2Topic(IMU_TOPIC, IMU_TYPE)
CUSTOM_TOPIC = '/vendor/sample'
CUSTOM_TYPE = 'vendor_msgs/msg/Sample'       # not installed here
#: deep enough for a whole test bag: nothing may be lost on the listener's side
DEEP = QoSProfile(depth=10000, reliability=ReliabilityPolicy.RELIABLE)
OWN_NODES = {'daq_replay', 'rosbag2_listener'}


def imu_data(n: int, share: int):
    return [(T0 + (i // share) * share * 1_000_000, imu_bytes(T0 + i * 1_000_000, 0.01 * i,
                                                               'crew_seat'))
            for i in range(n)]


def bag_order(messages):
    return sorted(messages, key=lambda m: m[1])


class Listener(Node):
    """Raw messages per topic; /rosout and /parameter_events of this process left out."""

    def __init__(self, data: bool = True, clock_qos=SIMULATION_CHAIN, **kwargs):
        super().__init__('rosbag2_listener', **kwargs)
        self.raw = {IMU_TOPIC: [], ROSOUT_TOPIC: [], PARAMETER_EVENTS_TOPIC: []}
        self.clock, self.status = [], []
        self.create_subscription(Clock, names.CLOCK, self.clock.append, clock_qos)
        self.create_subscription(DiagnosticArray, names.DAQ_STATUS, self.status.append,
                                 STATUS)
        if data:
            self.subscribe_data()

    def subscribe_data(self):
        def keep(topic, cls, origin):
            def callback(raw):
                if origin(deserialize_message(raw, cls)) not in OWN_NODES:
                    self.raw[topic].append(raw)
            return callback
        self.create_subscription(Imu, IMU_TOPIC, self.raw[IMU_TOPIC].append, DEEP, raw=True)
        self.create_subscription(Log, ROSOUT_TOPIC, keep(ROSOUT_TOPIC, Log, lambda m: m.name),
                                 DEEP, raw=True)
        self.create_subscription(ParameterEvent, PARAMETER_EVENTS_TOPIC,
                                 keep(PARAMETER_EVENTS_TOPIC, ParameterEvent,
                                      lambda m: m.node.lstrip('/')), DEEP, raw=True)

    def from_bag(self, topic):
        """What arrived on ``topic`` that this test process did not publish itself."""
        return self.raw[topic]


def _clock_ns(msg) -> int:
    return msg.clock.sec * 10**9 + msg.clock.nanosec


def _replay(ctx, bag, **params):
    overrides = [Parameter('bag_path', value=str(bag)), Parameter('wait_for_subscribers', value=1),
                 Parameter('fast', value=True)]
    overrides += [Parameter(k, value=v) for k, v in params.items()]
    return DaqReplayNode(context=ctx, parameter_overrides=overrides)


def _status_values(listener):
    last = listener.status[-1].status[0]
    return last, {kv.key: kv.value for kv in last.values}


@pytest.mark.parametrize('case', ['record_all_v4', 'record_all_foxy_reindexed',
                                  'split_equal_times'])
def test_every_message_of_every_topic_in_the_bags_order(tmp_path, case):
    """`-a` bags: metadata version 4 (Foxy), and a Foxy recording re-indexed by a later
    rosbag2 (version 6), whose channels' QoS text differs from metadata.yaml's (it
    replayed 0 of its 20 data messages and exited 0); a bag of 7 files with 25 messages
    per receive time.
    """
    if case == 'record_all_v4':
        bag = record_all_bag(tmp_path / 'bag', IMU, imu_data(20, 1), version=4)
    elif case == 'record_all_foxy_reindexed':
        bag = record_all_bag(tmp_path / 'bag', IMU, imu_data(20, 1), version=6,
                             recorded_on_foxy=True)
    else:
        bag = record_all_bag(tmp_path / 'bag', IMU, imu_data(5000, 25), version=9,
                             messages_per_file=900, log_every=5, chunk_size_bytes=2048)
        assert len(bag.files) == 7
    total = len(bag.messages)
    with ros_context() as ctx:
        # /clock matched first, then the data topics: the replay (waiting for a subscriber
        # on each of them) starts only when every /clock message will arrive too
        # every /clock value of a short bag; of a long one, as rclpy's TimeSource subscribes
        # (the publisher keeps the last 10: a clock's latest value is what counts)
        every_clock = len(bag.messages) <= daq_replay_node.FAST_BATCH
        listener = Listener(context=ctx, data=False, clock_qos=SIMULATION_CHAIN
                            if every_clock else CLOCK_QOS)
        replay = _replay(ctx, bag.path)
        with executor_with(ctx, listener, replay) as ex:
            assert spin_until(ex, lambda: replay._clock_pub.get_subscription_count() >= 1, 30.0)
            assert replay.published == 0
            listener.subscribe_data()
            clock_expected = total if every_clock else 1
            last_ns = max(t for _, t, _ in bag.messages)
            assert spin_until(ex, lambda: replay.done and all(
                len(listener.from_bag(t)) >= bag.counts[t] for t in bag.counts)
                and len(listener.clock) >= clock_expected
                and _clock_ns(listener.clock[-1]) == last_ns, timeout=120.0), replay.error
            assert spin_until(ex, lambda: listener.status and _status_values(listener)[1][
                'end_of_file'] == 'true', timeout=10.0)
        assert replay.error is None
        assert replay.published == replay.total == total
    for topic in bag.counts:
        assert listener.from_bag(topic) == [raw for t, _, raw in bag_order(bag.messages)
                                            if t == topic]
    # one /clock per message, with its receive time: in the bag's order
    clock = [_clock_ns(c) for c in listener.clock]
    times = [t for _, t, _ in bag_order(bag.messages)]
    if clock_expected == total:
        assert clock == times
    else:
        assert clock == sorted(clock) and set(clock) <= set(times) and clock[-1] == times[-1]
    status, values = _status_values(listener)
    assert status.level == DiagnosticStatus.OK
    assert values['published'] == values['messages_in_bag'] == str(total)


def test_topics_parameter_plays_only_those(tmp_path):
    bag = record_all_bag(tmp_path / 'bag', IMU, imu_data(20, 2), version=5)
    with ros_context() as ctx:
        listener = Listener(context=ctx)
        replay = _replay(ctx, bag.path, topics=f'{IMU_TOPIC},{PARAMETER_EVENTS_TOPIC}')
        with executor_with(ctx, listener, replay) as ex:
            assert spin_until(ex, lambda: replay.done and len(listener.raw[IMU_TOPIC]) >= 20
                              and len(listener.from_bag(PARAMETER_EVENTS_TOPIC)) >= 2, 60.0)
            assert replay.error is None
    assert replay.played_topics == [IMU_TOPIC, PARAMETER_EVENTS_TOPIC]
    assert replay.published == replay.total == 22
    assert listener.from_bag(ROSOUT_TOPIC) == []
    assert listener.raw[IMU_TOPIC] == [raw for t, _, raw in bag.messages if t == IMU_TOPIC]


def _bag_with_unknown_type(path):
    custom = Rosbag2Topic(CUSTOM_TOPIC, CUSTOM_TYPE, definition='float64 x\n')
    messages = [(IMU_TOPIC, t, raw) for t, raw in imu_data(30, 3)]
    messages += [(CUSTOM_TOPIC, T0 + i * 10_000_000, b'\x00\x01\x00\x00' + struct.pack('<d', i))
                 for i in range(3)]
    return write_rosbag2_bag(path, [IMU, custom], sorted(messages, key=lambda m: m[1]),
                             messages_per_file=15)


def test_unknown_type_refused_unless_skipped(tmp_path):
    bag = _bag_with_unknown_type(tmp_path / 'bag')
    from afv_data.bags import BagError
    with ros_context() as ctx:
        listener = Listener(context=ctx)
        with pytest.raises(BagError) as refused:      # at start: one line, exit 2
            _replay(ctx, bag.path)
        for fragment in (CUSTOM_TOPIC, CUSTOM_TYPE, 'not installed', 'skip_unknown_types'):
            assert fragment in str(refused.value)
        skipping = _replay(ctx, bag.path, skip_unknown_types=True)
        with executor_with(ctx, listener, skipping) as ex:
            assert spin_until(ex, lambda: skipping.done and len(listener.raw[IMU_TOPIC])
                              >= 30, timeout=60.0), skipping.error
            assert spin_until(ex, lambda: listener.status and _status_values(listener)[1][
                'end_of_file'] == 'true', timeout=10.0)
    assert skipping.error is None and skipping.published == 30
    assert skipping.skipped_topics == [(CUSTOM_TOPIC, CUSTOM_TYPE)]
    assert _status_values(listener)[1]['skipped_topics'] == CUSTOM_TOPIC
    assert listener.raw[IMU_TOPIC] == [raw for t, _, raw in bag.messages if t == IMU_TOPIC]


def test_start_offset_beyond_the_bag_is_refused_at_start(tmp_path):
    bag = record_all_bag(tmp_path / 'bag', IMU, imu_data(20, 1))
    span_s = 19e-3
    with ros_context() as ctx:
        with pytest.raises(BagError) as error:
            _replay(ctx, bag.path, start_offset_s=0.5)
    text = str(error.value)
    assert 'start_offset_s 0.5 s' in text and f'{span_s:g} s long' in text and str(bag.path) in text


def test_messages_lost_by_the_reader_are_an_error(tmp_path, monkeypatch):
    """A reader that silently yields one message less: the node's own count says so at the
    end of the pass (ERROR, the counts), instead of 'end of file'.
    """
    bag = record_all_bag(tmp_path / 'bag', IMU, imu_data(20, 1))
    real = daq_replay_node.read_messages

    def losing(path, selected=None):
        for i, item in enumerate(real(path, selected)):
            if i != 7:
                yield item
    monkeypatch.setattr(daq_replay_node, 'read_messages', losing)
    with ros_context() as ctx:
        listener = Listener(context=ctx)
        replay = _replay(ctx, bag.path)
        with executor_with(ctx, listener, replay) as ex:
            assert spin_until(ex, lambda: replay.done, timeout=60.0)
            assert spin_until(ex, lambda: any(s.status[0].level == DiagnosticStatus.ERROR
                                              for s in listener.status), timeout=10.0)
    total = len(bag.messages)
    assert replay.error is not None and f'{total - 1}' in replay.error
    assert f'holds {total}' in replay.error and '1 lost' in replay.error


# --- the CLI -------------------------------------------------------------------------------
def _one_error_line(err):
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith('afv-ride daq: error: '), err
    return lines[0]


def test_cli_replays_a_record_all_bag_whole(tmp_path, guarded_init, capsys):
    bag = record_all_bag(tmp_path / 'bag', IMU, imu_data(20, 4), version=4,
                         messages_per_file=10)
    assert main(['daq', 'replay', str(bag.path), '--fast', '--json']) == 0
    result = json.loads(capsys.readouterr().out)
    assert result['published'] == result['messages_in_bag'] == len(bag.messages)
    assert sorted(result['topics']) == sorted(bag.counts) and result['error'] is None
    assert main(['daq', 'replay', str(bag.path), '--fast', '--topics', IMU_TOPIC, '--json']) == 0
    result = json.loads(capsys.readouterr().out)
    assert result['published'] == 20 and result['topics'] == [IMU_TOPIC]
    assert guarded_init == [True, True]


def test_cli_unknown_type_and_unknown_topic(tmp_path, guarded_init, capsys):
    bag = _bag_with_unknown_type(tmp_path / 'bag')
    assert main(['daq', 'replay', str(bag.path), '--fast']) == 2
    captured = capsys.readouterr()
    line = _one_error_line(captured.err)
    for fragment in (CUSTOM_TOPIC, CUSTOM_TYPE, '--skip-unknown-types', '--topics'):
        assert fragment in line
    assert main(['daq', 'replay', str(bag.path), '--fast', '--topics', '/nope']) == 2
    assert '/nope' in _one_error_line(capsys.readouterr().err)
    assert guarded_init == []                               # both refused before ROS
    assert main(['daq', 'replay', str(bag.path), '--fast', '--skip-unknown-types',
                 '--json']) == 0
    captured = capsys.readouterr()
    result = json.loads(captured.out)
    assert result['published'] == 30 and result['skipped_topics'] == {CUSTOM_TOPIC: CUSTOM_TYPE}
    warning = [line for line in captured.err.splitlines() if 'warning' in line]
    assert len(warning) == 1 and CUSTOM_TOPIC in warning[0] and '3 messages' in warning[0]
    assert main(['daq', 'replay', str(bag.path), '--fast', '--topics', IMU_TOPIC,
                 '--json']) == 0                            # choosing the topics is enough
    assert json.loads(capsys.readouterr().out)['published'] == 30
