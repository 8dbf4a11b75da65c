"""A recorder in a namespace records the graph of that namespace only.

The recorder's ``topics`` are names of afv_interfaces.names (relative): resolved in the
node's namespace, as the graph's publishers resolve theirs. A talker of the same relative
topic in another namespace is not recorded; a global name stays global. With the default
``topics`` (``[]``) the namespace's graph is recorded (afv_ride.nodes.recording_scope).
"""
from afv_data.bags import bag_info
from afv_data.bags.messages import imu_bytes
from afv_data.bags.testing import decoded_messages
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu

from afv_interfaces import names
from afv_interfaces.qos import SIMULATION_CHAIN, STATUS, qos_for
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


def _statuses(*hardware_ids: str, name: str = 'status') -> DiagnosticArray:
    return DiagnosticArray(status=[DiagnosticStatus(name=name, hardware_id=h)
                                   for h in hardware_ids])


def test_default_topics_record_the_namespaces_graph_only(tmp_path):
    """Default ``topics`` in /vehicle_1: its topics; /clock its node alone publishes; its
    nodes' statuses on the shared /diagnostics (message by message); nothing of /vehicle_2,
    of a global topic only /vehicle_2 publishes, or of one both publish. An explicit list
    (the /vehicle_3 recorder) is recorded as given, whole.
    """
    bag, explicit_bag = tmp_path / 'vehicle_1', tmp_path / 'explicit'
    ours, theirs = (names.absolute(names.DAQ_IMU, ns) for ns in ('/vehicle_1', '/vehicle_2'))
    with ros_context() as ctx:
        mine = Node('terrain', namespace='/vehicle_1', context=ctx)
        other = Node('terrain', namespace='/vehicle_2', context=ctx)
        imu = [n.create_publisher(Imu, names.DAQ_IMU, SIMULATION_CHAIN) for n in (mine, other)]
        clock = mine.create_publisher(Clock, names.CLOCK, qos_for(names.CLOCK))
        theirs_only = other.create_publisher(Imu, '/shared/theirs', SIMULATION_CHAIN)
        both = [n.create_publisher(Imu, '/shared/both', SIMULATION_CHAIN) for n in (mine, other)]
        diagnostics = [n.create_publisher(DiagnosticArray, names.DIAGNOSTICS, STATUS)
                       for n in (mine, other)]
        recorder = RecorderNode(context=ctx, namespace='/vehicle_1', parameter_overrides=[
            Parameter('bag_path', value=str(bag)), Parameter('discovery_period_s', value=0.05)])
        explicit = RecorderNode(context=ctx, namespace='/vehicle_3', parameter_overrides=[
            Parameter('bag_path', value=str(explicit_bag)),
            Parameter('topics', value=[names.DIAGNOSTICS, theirs]),
            Parameter('discovery_period_s', value=0.05)])
        tapped = set()      # (status name, hardware_id) of what the recorder wrote
        recorder.tap = lambda topic, data: topic == names.DIAGNOSTICS and tapped.update(
            (s.name, s.hardware_id) for s in deserialize_message(data, DiagnosticArray).status)
        with executor_with(ctx, mine, other, recorder, explicit) as ex:
            assert spin_until(ex, lambda: imu[0].get_subscription_count() == 1
                              and clock.get_subscription_count() >= 1
                              and imu[1].get_subscription_count() == 1       # explicit's
                              and all(p.get_subscription_count() == 2 for p in diagnostics),
                              timeout=30.0), recorder.recorded_topics
            for i in range(N):
                for pub in imu + [theirs_only] + both:
                    pub.publish(imu_bytes(i * 1_000_000, 0.1 * i, names.FRAME_SEAT))
                clock.publish(Clock(clock=Time(sec=i)))
            diagnostics[0].publish(_statuses('/vehicle_1/terrain'))
            diagnostics[0].publish(_statuses('terrain'))          # not a node's full name
            diagnostics[1].publish(_statuses('/vehicle_2/terrain'))
            diagnostics[1].publish(_statuses('/vehicle_2/dynamics', '/vehicle_1/dynamics',
                                             name='last'))
            explicit_ids = set()
            explicit.tap = lambda topic, data: explicit_ids.update(
                s.hardware_id for s in deserialize_message(data, DiagnosticArray).status)
            assert spin_until(ex, lambda: recorder.message_counts.get(ours) == N
                              and recorder.message_counts.get(names.CLOCK) == N
                              and explicit.message_counts.get(theirs) == N
                              and '/vehicle_2/dynamics' in explicit_ids
                              and ('last', '/vehicle_1/dynamics') in tapped
                              and ('status', '/vehicle_1/terrain') in tapped, timeout=30.0), (
                recorder.message_counts, tapped)
            assert recorder.recorded_topics == sorted([ours, names.CLOCK, names.DIAGNOSTICS])
            recorder.close()
            explicit.close()
    recorded = decoded_messages(bag)
    assert sorted(recorded) == sorted([ours, names.CLOCK, names.DIAGNOSTICS])
    assert [m.clock.sec for m in recorded[names.CLOCK]] == list(range(N))
    kept = [(a.status[0].name, [s.hardware_id for s in a.status])
            for a in recorded[names.DIAGNOSTICS]]
    assert ('status', ['/vehicle_1/terrain']) in kept
    assert ('last', ['/vehicle_1/dynamics']) in kept      # the mixed array, filtered
    assert all(h.startswith('/vehicle_1/') for _, ids in kept for h in ids), kept
    # explicit topics: as given, whole (another namespace's topic and every status)
    assert sorted(bag_info(explicit_bag).topics) == sorted([names.DIAGNOSTICS, theirs])


def test_a_global_topic_stops_being_recorded_when_another_namespace_publishes_it(tmp_path):
    bag = tmp_path / 'vehicle_1'
    with ros_context() as ctx:
        mine = Node('terrain', namespace='/vehicle_1', context=ctx)
        other = Node('terrain', namespace='/vehicle_2', context=ctx)
        clock = mine.create_publisher(Clock, names.CLOCK, qos_for(names.CLOCK))
        recorder = RecorderNode(context=ctx, namespace='/vehicle_1', parameter_overrides=[
            Parameter('bag_path', value=str(bag)), Parameter('discovery_period_s', value=0.05)])
        with executor_with(ctx, mine, other, recorder) as ex:
            assert spin_until(ex, lambda: clock.get_subscription_count() == 1, timeout=30.0)
            for i in range(N):
                clock.publish(Clock(clock=Time(sec=i)))
            assert spin_until(ex, lambda: recorder.message_counts.get(names.CLOCK) == N,
                              timeout=30.0)
            theirs = other.create_publisher(Clock, names.CLOCK, qos_for(names.CLOCK))
            # evidence: the recorder unsubscribes (its discovery sees the second publisher)
            assert spin_until(ex, lambda: names.CLOCK not in recorder.recorded_topics,
                              timeout=30.0)
            theirs.publish(Clock(clock=Time(sec=1000)))
            clock.publish(Clock(clock=Time(sec=N)))
            recorder.close()
    assert [m.clock.sec for m in decoded_messages(bag)[names.CLOCK]] == list(range(N))
