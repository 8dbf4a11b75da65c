"""A recorder in a namespace records the graph's relative topics of that namespace only.

The recorder's ``topics`` are names of afv_interfaces.names (relative): resolved in the
node's namespace, as the graph's publishers resolve theirs. A talker of the same relative
topic in another namespace is not recorded; a global name stays global.
"""
from afv_data.bags import bag_info
from afv_data.bags.messages import imu_bytes
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import Imu

from afv_interfaces import names
from afv_interfaces.qos import SIMULATION_CHAIN
from afv_interfaces.testing import executor_with, ros_context, spin_until
from afv_ride.nodes.recorder_node import RecorderNode

N = 20


def test_relative_topics_are_recorded_in_the_recorders_namespace(tmp_path):
    bag = tmp_path / 'vehicle_2'
    ours = names.absolute(names.DAQ_IMU, '/vehicle_2')
    with ros_context() as ctx:
        mine = Node('talker', namespace='/vehicle_2', context=ctx)
        other = Node('talker', namespace='/vehicle_3', context=ctx)
        pubs = [node.create_publisher(Imu, names.DAQ_IMU, SIMULATION_CHAIN)
                for node in (mine, other)]
        recorder = RecorderNode(context=ctx, namespace='/vehicle_2', parameter_overrides=[
            Parameter('bag_path', value=str(bag)), Parameter('topics', value=[names.DAQ_IMU]),
            Parameter('discovery_period_s', value=0.05)])
        with executor_with(ctx, mine, other, recorder) as ex:
            assert spin_until(ex, lambda: pubs[0].get_subscription_count() > 0, timeout=20.0)
            for i in range(N):
                for pub in pubs:
                    pub.publish(imu_bytes(i * 1_000_000, 0.1 * i, names.FRAME_SEAT))
            assert spin_until(ex, lambda: recorder.message_counts.get(ours) == N, timeout=20.0)
            assert recorder.recorded_topics == [ours]
            assert pubs[1].get_subscription_count() == 0     # /vehicle_3's: never subscribed
            recorder.close()
    info = bag_info(bag)
    assert sorted(info.topics) == [ours] and info.topics[ours].message_count == N
