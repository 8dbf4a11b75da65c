"""DAQ replay of bags whose topic names are not absolute (``AAA``), as rosbag2 may write them.

The rule is rosbag2's player's (and rcl's): a publisher created with a relative name takes it
in its node's namespace, so ``AAA`` goes out as ``/AAA`` from a node in the root namespace and
as ``/v1/AAA`` from one in ``/v1``. The expected names below are written out by hand from that
rule; the expected bytes are what the bag generator wrote.
"""
from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import pytest
from afv_data.bags.messages import IMU_TYPE, imu_bytes
from afv_data.bags.testing import Rosbag2Topic, write_rosbag2_bag
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu

from afv_interfaces.testing import LoggedProcess, executor_with, ros_context, spin_until
from afv_ride.cli.main import main
from afv_ride.nodes.daq_replay_node import DaqReplayNode

T0 = 1_700_000_000_000_000_000
N = 12
DEEP = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)


def _bag(path, topics=('AAA',)):
    messages = [(name, T0 + i * 1_000_000, imu_bytes(T0 + i * 1_000_000, 0.1 * i, 'seat'))
                for i in range(N) for name in topics]
    return write_rosbag2_bag(path, [Rosbag2Topic(t, IMU_TYPE) for t in topics], messages)


class Listener(Node):
    def __init__(self, topic: str, **kwargs):
        super().__init__('relative_listener', **kwargs)
        self.raw = []
        self.create_subscription(Imu, topic, self.raw.append, DEEP, raw=True)


@pytest.mark.parametrize(('namespace', 'topics', 'received_on'), [
    ('/', None, '/AAA'),                 # every topic of the bag
    ('/', ['AAA'], '/AAA'),              # the bag's own spelling selects it
    ('/', ['/AAA'], '/AAA'),             # so does its resolved name
    ('/v1', ['AAA'], '/v1/AAA'),         # resolved in the node's namespace
])
def test_node_plays_a_relative_topic_resolved_in_its_namespace(tmp_path, namespace, topics,
                                                               received_on):
    """It was refused with InvalidParameterValueException ('not an absolute topic name')."""
    bag = _bag(tmp_path / 'bag')
    overrides = [Parameter('bag_path', value=str(bag.path)), Parameter('fast', value=True),
                 Parameter('wait_for_subscribers', value=1)]
    if topics is not None:
        overrides.append(Parameter('topics', value=topics))
    with ros_context() as ctx:
        listener = Listener(received_on, context=ctx)
        replay = DaqReplayNode(context=ctx, namespace=namespace, parameter_overrides=overrides)
        with executor_with(ctx, listener, replay) as ex:
            assert spin_until(ex, lambda: replay.done and len(listener.raw) >= N, 60.0), \
                replay.error
        assert replay.error is None and replay.published == N
        assert replay.played_topics == ['AAA']
    assert listener.raw == [raw for *_, raw in bag.messages]


def _one_error_line(err: str) -> str:
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith('afv-ride daq: error: '), err
    assert 'Traceback' not in err
    return lines[0]


def test_cli_refuses_an_invalid_bag_topic_name_before_ros(tmp_path, guarded_init, capsys):
    """``1bad`` is no ROS name (a token starts with a digit): one line naming it, exit 2,
    ROS not started; ``--topics AAA`` plays the other topic; an invalid ``--topics`` name
    is refused naming the option.
    """
    bag = _bag(tmp_path / 'bag', topics=('AAA', '1bad'))
    assert main(['daq', 'replay', str(bag.path), '--fast']) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert "'1bad'" in line and 'not a valid ROS topic name' in line and '--topics' in line
    assert 'start with a number' in line and ', at ' not in line    # rcl's reason, no C file
    assert main(['daq', 'replay', str(bag.path), '--fast', '--topics', 'a b']) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert "--topics: 'a b' is not a valid ROS topic name" in line
    assert guarded_init == []
    assert main(['daq', 'replay', str(bag.path), '--fast', '--topics', 'AAA', '--json']) == 0
    result = json.loads(capsys.readouterr().out)
    assert result['published'] == N and result['topics'] == ['AAA'] and result['error'] is None


def _afv_ride() -> list[str]:
    script = Path(sys.executable).with_name('afv-ride')
    return [str(script)] if script.exists() else [sys.executable, '-m', 'afv_ride.cli.main']


def test_cli_plays_a_relative_topic_to_a_subscriber_of_its_resolved_name(tmp_path):
    """``afv-ride daq replay BAG --topics AAA``: the messages arrive on ``/AAA`` in another
    process (it was a traceback and 0 messages).
    """
    bag = _bag(tmp_path / 'bag')
    _played_in_another_process(_afv_ride() + [
        'daq', 'replay', str(bag.path), '--fast', '--topics', 'AAA', '--wait-for-subscribers',
        '1'], '/AAA', bag, f'{bag.path}: {N} messages replayed', 'AAA (as /AAA)')


def _played_in_another_process(argv: list[str], topic: str, bag, *evidence: str) -> None:
    """``argv`` plays ``bag`` to a subscriber of ``topic`` here, exits 0, says ``evidence``."""
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    with ros_context() as ctx:
        listener = Listener(topic, context=ctx)
        with executor_with(ctx, listener) as ex, LoggedProcess(argv, env=env) as proc:
            assert spin_until(ex, lambda: proc.proc.poll() is not None
                              and len(listener.raw) >= N, 120.0), proc.text
            status = proc.wait(timeout=30)
    assert status == 0, proc.text
    assert 'Traceback' not in proc.text
    for text in evidence:
        assert text in proc.text
    assert listener.raw == [raw for *_, raw in bag.messages]


def test_node_executable_plays_a_relative_topic_in_its_namespace(tmp_path):
    """``daq_replay_node --ros-args -r __ns:=/v1 -p topics:=[AAA]``: on ``/v1/AAA`` in
    another process (it was refused: "'AAA' is not an absolute topic name").
    """
    bag = _bag(tmp_path / 'bag')
    node = Path(sys.executable).with_name('daq_replay_node')
    argv = ([str(node)] if node.exists()
            else [sys.executable, '-m', 'afv_ride.nodes.daq_replay_node'])
    _played_in_another_process(argv + [
        '--ros-args', '-r', '__ns:=/v1', '-p', f'bag_path:={bag.path}', '-p', 'topics:=[AAA]',
        '-p', 'fast:=true', '-p', 'wait_for_subscribers:=1'], '/v1/AAA', bag,
        f'end of file after {N} messages')
