"""A recorder killed with SIGKILL at any moment leaves a bag that `afv-ride daq recover`
repairs, losing at most one chunk of what it had received.

The recorder runs as its own process; this test publishes the messages (so it knows
what was sent, byte for byte) and kills the recorder at moments shown by evidence, never
after a fixed sleep: its log line ``recording into BAG`` (bag created, no topic yet), its
log line ``recording TOPIC`` (subscribed, no message yet), and, after N messages, the
bag file grown to hold at least N - one chunk's worth of them in whole chunks (counted
with a record scan written from the MCAP specification). The repaired bag is read with
rosbags and with the mcap library: the messages must be exactly the first ones sent.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from afv_data.bags import BagTruncatedError, read_messages
from afv_data.bags.messages import imu_bytes
from afv_data.bags.testing import MCAP_MAGIC, messages_in_whole_chunks
from afv_data.bags.writer import DEFAULT_CHUNK_SIZE_BYTES
from mcap.reader import make_reader
from rclpy.node import Node
from rosbags.rosbag2 import Reader
from sensor_msgs.msg import Imu

from afv_interfaces.qos import SIMULATION_CHAIN
from afv_interfaces.testing import LoggedProcess, ros_context

pytestmark = pytest.mark.ros

VENV_BIN = Path(sys.executable).parent
TOPIC = '/kill_test/seat/imu'
IMU = 'sensor_msgs/msg/Imu'
MESSAGE_RECORD_OVERHEAD = 9 + 2 + 4 + 8 + 8   # opcode, length; channel, sequence, 2 times


def _sent(n: int) -> list[bytes]:
    return [imu_bytes(10**9 + i * 10**6, 0.01 * i, 'crew_seat') for i in range(n)]


def _chunk_worth(raw: bytes) -> int:
    """Messages of this size in one full chunk (it closes once it holds the chunk size)."""
    return -(-DEFAULT_CHUNK_SIZE_BYTES // (MESSAGE_RECORD_OVERHEAD + len(raw)))


def _messages_on_disk(mcap: Path) -> int:
    """Message records in the whole, uncompressed chunks of ``mcap`` (0 before its magic)."""
    data = mcap.read_bytes() if mcap.exists() else b''
    return messages_in_whole_chunks(data) if data[:8] == MCAP_MAGIC else 0


def _wait_for(condition, timeout: float, what: str) -> None:
    end = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < end, f'no evidence within {timeout} s: {what}'
        time.sleep(0.02)


def _recovered(bag: Path) -> tuple[dict[str, list[bytes]], list[bytes]]:
    """rosbags: {topic: [raw]} of every connection; mcap library: [raw] of TOPIC."""
    with Reader(bag) as reader:
        by_topic = {c.topic: [] for c in reader.connections}
        for conn, _, raw in reader.messages():
            by_topic[conn.topic].append(bytes(raw))
    (mcap,) = bag.glob('*.mcap')
    with mcap.open('rb') as f:
        mcap_raw = [bytes(m.data) for _, c, m in make_reader(f).iter_messages()
                    if c.topic == TOPIC]
    return by_topic, mcap_raw


@pytest.mark.parametrize('moment', ['before_any_topic', 'topic_without_messages',
                                    'after_messages'])
def test_killed_recorder_bag_is_recoverable(tmp_path, moment):
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    bag = tmp_path / 'killed'
    sent: list[bytes] = []
    bound = 0
    with ros_context() as ctx, LoggedProcess(
            [VENV_BIN / 'recorder_node', '--ros-args', '-p', f'bag_path:={bag}',
             '-p', f'topics:=[{TOPIC}]', '-p', 'discovery_period_s:=0.1'], env=env) as rec:
        talker = Node('kill_test_talker', context=ctx)
        try:
            assert rec.wait_for_line(r'recording into', timeout=120), rec.text
            if moment != 'before_any_topic':
                pub = talker.create_publisher(Imu, TOPIC, SIMULATION_CHAIN)
                assert rec.wait_for_line(rf'recording {TOPIC}', timeout=60), rec.text
            if moment == 'after_messages':
                _wait_for(lambda: pub.get_subscription_count() > 0, 60, 'recorder matched')
                sent = _sent(3 * _chunk_worth(_sent(1)[0]) + 17)
                for raw in sent:
                    pub.publish(raw)
                bound = len(sent) - _chunk_worth(sent[0])
                _wait_for(lambda: _messages_on_disk(bag / 'killed.mcap') >= bound, 120,
                          f'{bound} of {len(sent)} messages in whole chunks on disk')
            assert rec.signal(signal.SIGKILL)
            assert rec.wait(timeout=30) == -signal.SIGKILL
        finally:
            talker.destroy_node()
    assert not (bag / 'metadata.yaml').exists()
    with pytest.raises(BagTruncatedError, match='afv-ride daq recover'):
        list(read_messages(bag))

    done = subprocess.run([VENV_BIN / 'afv-ride', 'daq', 'recover', str(bag)], env=env,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr
    by_topic, mcap_raw = _recovered(bag)
    if moment == 'before_any_topic':
        assert by_topic == {} and mcap_raw == []
    else:
        assert list(by_topic) == [TOPIC]
        got = by_topic[TOPIC]
        assert len(got) >= bound                        # published - one chunk at most lost
        assert got == sent[:len(got)] and mcap_raw == got   # the first ones, byte for byte
    if not sent:
        assert 'no messages' in done.stdout and 'valid empty bag' in done.stdout, done.stdout
    again = subprocess.run([VENV_BIN / 'afv-ride', 'daq', 'recover', str(bag), '--json'],
                           env=env, capture_output=True, text=True, timeout=120)
    report = json.loads(again.stdout)
    assert report['messages'] == sum(map(len, by_topic.values()))
    # intact now, but a killed ride bag keeps its mark: it was not recorded to the end
    assert (report['completeness'], report['already_complete']) == ('unfinished', False)
    text = subprocess.run([VENV_BIN / 'afv-ride', 'daq', 'recover', str(bag)], env=env,
                          capture_output=True, text=True, timeout=120).stdout
    assert 'unfinished recording' in text and 'record the run again' in text, text
