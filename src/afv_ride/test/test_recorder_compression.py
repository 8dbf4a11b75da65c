"""The recorder's ``chunk_compression``: zstd chunks by default, plain ones with 'none';
either way every message sent is in the bag, byte for byte (read by the mcap library).
"""
from __future__ import annotations

import struct

import pytest
from afv_data.bags.messages import imu_bytes
from afv_data.bags.testing import mcap_records
from mcap.reader import make_reader
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import Imu

from afv_interfaces.qos import SIMULATION_CHAIN
from afv_interfaces.testing import executor_with, ros_context, spin_until
from afv_ride.nodes.recorder_node import RecorderNode

TOPIC = '/compression_test/seat/imu'


def _chunk_compressions(bag) -> set[str]:
    (mcap,) = bag.glob('*.mcap')
    names = set()
    for opcode, body in mcap_records(mcap.read_bytes()):
        if opcode == 0x06:
            length = struct.unpack_from('<I', body, 28)[0]
            names.add(body[32:32 + length].decode())
    return names


@pytest.mark.parametrize('setting,chunks', [(None, {'zstd'}), ('zstd', {'zstd'}),
                                            ('none', {''})])
def test_recorder_writes_the_chosen_chunk_compression(tmp_path, setting, chunks):
    bag = tmp_path / 'rec'
    overrides = [Parameter('bag_path', value=str(bag)), Parameter('topics', value=[TOPIC]),
                 Parameter('discovery_period_s', value=0.05)]
    if setting is not None:
        overrides.append(Parameter('chunk_compression', value=setting))
    sent = [imu_bytes(10**9 + i * 10**6, 0.01 * i, 'crew_seat') for i in range(600)]
    with ros_context() as ctx:
        talker = Node('compression_talker', context=ctx)
        pub = talker.create_publisher(Imu, TOPIC, SIMULATION_CHAIN)
        recorder = RecorderNode(context=ctx, parameter_overrides=overrides)
        assert recorder.get_parameter('chunk_compression').value == (setting or 'zstd')
        with executor_with(ctx, talker, recorder) as ex:
            assert spin_until(ex, lambda: pub.get_subscription_count() > 0, timeout=20.0)
            for raw in sent:
                pub.publish(raw)
            assert spin_until(ex, lambda: recorder.message_counts.get(TOPIC) == len(sent),
                              timeout=20.0)
            recorder.close()
    assert _chunk_compressions(bag) == chunks
    (mcap,) = bag.glob('*.mcap')
    with mcap.open('rb') as f:
        assert [bytes(m.data) for _, _, m in make_reader(f).iter_messages()] == sent
