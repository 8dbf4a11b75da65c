"""Recorder node in-process: N Imu messages in, the same N serialized messages in the bag."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys

import pytest
from mcap.reader import make_reader
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import Imu
from std_msgs.msg import String

from afv_dynamics import topics
from afv_dynamics.nodes.testing import executor_with, ros_context, spin_until
from afv_ride.bags import bag_info
from afv_ride.bags.messages import imu_bytes, string_bytes
from afv_ride.nodes.recorder_node import RecorderNode, compatible_qos, message_class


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
        pub = talker.create_publisher(Imu, topics.DAQ_IMU, topics.SIMULATION_CHAIN)
        note = talker.create_publisher(String, '/not_recorded', topics.STATUS)
        recorder = RecorderNode(context=ctx, parameter_overrides=[
            Parameter('bag_path', value=str(bag)),
            Parameter('topics', value=[topics.DAQ_IMU]),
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
            assert spin_until(ex, lambda: recorder.message_counts.get(topics.DAQ_IMU) == n,
                              timeout=10.0)
            assert recorder.recorded_topics == [topics.DAQ_IMU]
            recorder.close()
    got = _mcap_messages(bag)
    assert [(t, s) for t, s, _ in got] == [(topics.DAQ_IMU, 'sensor_msgs/msg/Imu')] * n
    assert [d for _, _, d in got] == sent                 # byte for byte, in order
    decoded = [deserialize_message(d, Imu) for _, _, d in got]
    assert [m.linear_acceleration.z for m in decoded] == [0.25 * i - 3.0 for i in range(n)]
    info = bag_info(bag)
    assert info.topics[topics.DAQ_IMU].message_count == n
    assert json.loads(info.custom_data['run_metadata']) == {'run': 'test', 'speed_kmh': 40}


def test_records_every_topic_when_list_empty_and_rejects_bad_parameters(tmp_path):
    bag = tmp_path / 'all'
    with ros_context() as ctx:
        from rclpy.node import Node
        talker = Node('talker2', context=ctx)
        pub = talker.create_publisher(String, '/some/status', topics.LATCHED)
        recorder = RecorderNode(context=ctx, parameter_overrides=[
            Parameter('bag_path', value=str(bag)), Parameter('discovery_period_s', value=0.05)])
        with executor_with(ctx, talker, recorder) as ex:
            pub.publish(string_bytes('latched before the recorder subscribed'))
            assert spin_until(ex, lambda: recorder.message_counts.get('/some/status') == 1,
                              timeout=10.0)
            result = recorder.set_parameters([Parameter('topics', value=['no_slash'])])[0]
            assert not result.successful and 'no_slash' in result.reason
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


@pytest.mark.parametrize('sig', [signal.SIGTERM, signal.SIGINT], ids=['SIGTERM', 'SIGINT'])
def test_recorder_main_closes_the_bag_on_signal(tmp_path, sig):
    bag = tmp_path / 'signalled'
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    proc = subprocess.Popen(
        [sys.executable, '-m', 'afv_ride.nodes.recorder_node', '--ros-args',
         '-p', f'bag_path:={bag}', '-p', 'run_metadata:=\'{"run": "signal"}\''],
        stderr=subprocess.PIPE, text=True, env=env)
    try:
        seen = []
        for line in proc.stderr:            # wait for the node to be up (ends at EOF)
            seen.append(line)
            if 'recording into' in line:
                break
        proc.send_signal(sig)
        rest = proc.stderr.read()
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert (bag / 'metadata.yaml').exists(), (proc.returncode, seen, rest)
    info = bag_info(bag)
    assert info.message_count == 0 and json.loads(info.custom_data['run_metadata']) == {
        'run': 'signal'}
