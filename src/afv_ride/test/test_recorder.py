"""Recorder node: N Imu messages in, the same N serialized messages in the bag; its clock,
its refusals of bad parameters and its clean end on a stop signal.
"""
from __future__ import annotations

import json
import os
import re
import signal
import sys
from pathlib import Path

import pytest
from afv_data.bags import bag_info
from afv_data.bags.messages import imu_bytes, string_bytes
from mcap.reader import make_reader
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import Imu
from std_msgs.msg import String

from afv_interfaces import names
from afv_interfaces.names import absolute
from afv_interfaces.qos import LATCHED, SIMULATION_CHAIN, STATUS
from afv_interfaces.testing import LoggedProcess, executor_with, ros_context, spin_until
from afv_ride.nodes.recorder_node import RecorderNode, compatible_qos, message_class

VENV_BIN = Path(sys.executable).parent


def _mcap_messages(bag):
    (path,) = bag.glob('*.mcap')
    with path.open('rb') as f:
        reader = make_reader(f)
        return [(channel.topic, schema.name, message.data)
                for schema, channel, message in reader.iter_messages()]


def test_records_exact_bytes_of_n_messages(tmp_path):
    bag = tmp_path / 'rec'
    n = 40
    with ros_context() as ctx:
        from rclpy.node import Node
        talker = Node('talker', context=ctx)
        pub = talker.create_publisher(Imu, absolute(names.DAQ_IMU), SIMULATION_CHAIN)
        note = talker.create_publisher(String, '/not_recorded', STATUS)
        recorder = RecorderNode(context=ctx, parameter_overrides=[
            Parameter('bag_path', value=str(bag)),
            Parameter('topics', value=[absolute(names.DAQ_IMU)]),
            Parameter('discovery_period_s', value=0.05),
            Parameter('run_metadata', value=json.dumps({'run': 'test', 'speed_kmh': 40}))])
        with executor_with(ctx, talker, recorder) as ex:
            assert spin_until(ex, lambda: pub.get_subscription_count() > 0, timeout=10.0)
            sent = []
            for i in range(n):
                # publish bytes (rclpy leaves CDR padding bytes undefined, so bytes from
                # serialize_message are not reproducible; these are, padding zeroed)
                raw = imu_bytes(100 * 10**9 + i * 10**6, 0.25 * i - 3.0, 'crew_seat')
                pub.publish(raw)
                note.publish(String(data='x'))
                sent.append(raw)
            assert spin_until(ex, lambda: recorder.message_counts.get(absolute(names.DAQ_IMU)) == n,
                              timeout=10.0)
            assert recorder.recorded_topics == [absolute(names.DAQ_IMU)]
            recorder.close()
    got = _mcap_messages(bag)
    assert [(t, s) for t, s, _ in got] == [(absolute(names.DAQ_IMU), 'sensor_msgs/msg/Imu')] * n
    assert [d for _, _, d in got] == sent                 # byte for byte, in order
    decoded = [deserialize_message(d, Imu) for _, _, d in got]
    assert [m.linear_acceleration.z for m in decoded] == [0.25 * i - 3.0 for i in range(n)]
    info = bag_info(bag)
    assert info.topics[absolute(names.DAQ_IMU)].message_count == n
    assert json.loads(info.custom_data['run_metadata']) == {'run': 'test', 'speed_kmh': 40}


def test_records_every_topic_when_list_empty_and_rejects_bad_parameters(tmp_path):
    bag = tmp_path / 'all'
    with ros_context() as ctx:
        from rclpy.node import Node
        talker = Node('talker2', context=ctx)
        pub = talker.create_publisher(String, '/some/status', LATCHED)
        recorder = RecorderNode(context=ctx, parameter_overrides=[
            Parameter('bag_path', value=str(bag)), Parameter('discovery_period_s', value=0.05)])
        with executor_with(ctx, talker, recorder) as ex:
            pub.publish(string_bytes('latched before the recorder subscribed'))
            assert spin_until(ex, lambda: recorder.message_counts.get('/some/status') == 1,
                              timeout=10.0)
            result = recorder.set_parameters([Parameter('topics', value=['no such'])])[0]
            assert not result.successful and 'no such' in result.reason
            result = recorder.set_parameters([Parameter('discovery_period_s', value=-1.0)])[0]
            assert not result.successful
    raw = [d for t, _, d in _mcap_messages(bag) if t == '/some/status']
    assert raw == [string_bytes('latched before the recorder subscribed')]


def test_qos_rule_and_type_import():
    reliable = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)
    best = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
    assert compatible_qos([reliable]).reliability == ReliabilityPolicy.RELIABLE
    assert compatible_qos([reliable]).durability == DurabilityPolicy.TRANSIENT_LOCAL
    mixed = compatible_qos([reliable, best])
    assert mixed.reliability == ReliabilityPolicy.BEST_EFFORT
    assert mixed.durability == DurabilityPolicy.VOLATILE
    assert message_class('sensor_msgs/msg/Imu') is Imu
    with pytest.raises(ValueError, match='nope_msgs/msg/X'):
        message_class('nope_msgs/msg/X')


def test_discovery_runs_on_the_steady_clock_with_sim_time_and_no_clock(tmp_path):
    # Fast mode: /clock starts only once the recorder has subscribed, so the discovery
    # timer must not wait for simulation time. Nothing publishes /clock here.
    bag = tmp_path / 'sim'
    with ros_context() as ctx:
        from rclpy.node import Node
        talker = Node('sim_talker', context=ctx)
        pub = talker.create_publisher(Imu, absolute(names.DAQ_IMU), SIMULATION_CHAIN)
        recorder = RecorderNode(context=ctx, parameter_overrides=[
            Parameter('bag_path', value=str(bag)),
            Parameter('topics', value=[absolute(names.DAQ_IMU)]),
            Parameter('discovery_period_s', value=0.05), Parameter('use_sim_time', value=True)])
        with executor_with(ctx, talker, recorder) as ex:
            assert spin_until(ex, lambda: recorder.recorded_topics == [absolute(names.DAQ_IMU)],
                              timeout=20.0), 'the recorder never discovered the publisher'
            assert recorder.get_clock().now().nanoseconds == 0    # sim time: no /clock yet
            assert spin_until(ex, lambda: pub.get_subscription_count() > 0, timeout=10.0)
            raw = imu_bytes(5 * 10**9, 1.5, 'crew_seat')
            pub.publish(raw)
            assert spin_until(ex, lambda: recorder.message_counts.get(absolute(names.DAQ_IMU)) == 1,
                              timeout=10.0)
            recorder.close()
    assert [d for _, _, d in _mcap_messages(bag)] == [raw]


#: (parameter override, parameter the one-line refusal must name)
BAD_PARAMETERS = [('bag_path:=5', 'bag_path'), ('topics:=notalist', 'topics'),
                  ('discovery_period_s:=-1.0', 'discovery_period_s'),
                  ('run_metadata:=[1]', 'run_metadata'), ("topics:=['no such']", 'no such'),
                  ('chunk_compression:=lz4', 'chunk_compression')]


@pytest.mark.ros
@pytest.mark.parametrize('override,named', BAD_PARAMETERS, ids=[n for n, _ in BAD_PARAMETERS])
def test_bad_parameter_is_refused_in_one_line_and_leaves_no_bag(tmp_path, override, named):
    bag = tmp_path / 'never'
    args = ['-p', override] + ([] if override.startswith('bag_path') else
                               ['-p', f'bag_path:={bag}'])
    with LoggedProcess([VENV_BIN / 'recorder_node', '--ros-args', *args], cwd=tmp_path,
                       env=dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')) as proc:
        status = proc.wait(timeout=120)
    err = proc.stderr.strip()
    assert status == 2, proc.text
    assert len(err.splitlines()) == 1 and err.startswith('recorder_node: error: '), err
    assert named in err and 'Traceback' not in proc.text
    assert sorted(p.name for p in tmp_path.iterdir()) == []       # no bag, not even default


@pytest.mark.ros
@pytest.mark.parametrize('sig', [signal.SIGTERM, signal.SIGINT], ids=['SIGTERM', 'SIGINT'])
def test_recorder_main_closes_the_bag_on_signal_without_an_error(tmp_path, sig):
    bag = tmp_path / 'signalled'
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    with LoggedProcess([VENV_BIN / 'recorder_node', '--ros-args', '-p', f'bag_path:={bag}',
                        '-p', 'run_metadata:=\'{"run": "signal"}\''], env=env) as proc:
        assert proc.wait_for_line(r'recording into', timeout=120), proc.text
        proc.signal(sig)
        status = proc.wait(timeout=60)
    assert status == 0, proc.text
    assert proc.wait_for_line(rf'bag {bag} closed', timeout=0), proc.text
    # "Failed to publish log message to rosout" and the like: a normal end says no error
    assert not re.search(r'Failed|Error|error|Traceback|Exception', proc.text), proc.text
    assert (bag / 'metadata.yaml').exists()
    info = bag_info(bag)
    assert info.message_count == 0 and json.loads(info.custom_data['run_metadata']) == {
        'run': 'signal'}


def test_a_topics_change_is_followed_and_start_only_settings_stay(tmp_path):
    """``topics`` set while running: the next discovery records the new name (the node's
    typed settings follow the set); the start-only settings (read-only) are refused.
    """
    bag = tmp_path / 'follow'
    with ros_context() as ctx:
        from rclpy.node import Node
        talker = Node('talker3', context=ctx)
        first = talker.create_publisher(String, '/first', LATCHED)
        second = talker.create_publisher(String, '/second', LATCHED)
        recorder = RecorderNode(context=ctx, parameter_overrides=[
            Parameter('bag_path', value=str(bag)), Parameter('topics', value=['/first']),
            Parameter('discovery_period_s', value=0.05)])
        with executor_with(ctx, talker, recorder) as ex:
            first.publish(String(data='one'))
            second.publish(String(data='two'))
            assert spin_until(ex, lambda: recorder.message_counts.get('/first') == 1,
                              timeout=10.0)
            assert '/second' not in recorder.message_counts
            result, = recorder.set_parameters([Parameter('topics', value=['/first',
                                                                           '/second'])])
            assert result.successful, result.reason
            assert spin_until(ex, lambda: recorder.message_counts.get('/second') == 1,
                              timeout=10.0)
            result, = recorder.set_parameters([Parameter('discovery_period_s', value=1.0)])
            assert not result.successful
            assert recorder.get_parameter('discovery_period_s').value == 0.05
