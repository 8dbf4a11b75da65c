"""Failures the dynamics node used to keep to itself: disabled live comfort, stamp 0."""
import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rcl_interfaces.msg import Log
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu, JointState

from afv_dynamics.comfort import minimum_sample_rate
from afv_dynamics.nodes.dynamics_node import STREAM_STATUS, DynamicsNode
from afv_interfaces import names
from afv_interfaces.messages import joint_state, stamp_to_ns
from afv_interfaces.qos import SIMULATION_CHAIN, STATUS
from afv_interfaces.testing import executor_with, ros_context, spin_until

STREAM = STREAM_STATUS


def _values(status: DiagnosticStatus) -> dict[str, str]:
    return {kv.key: kv.value for kv in status.values}


class Probe:
    """Publishes wheel inputs; collects seat outputs, /diagnostics and the node's log lines."""

    def __init__(self, ctx, of: str):
        import rclpy
        self.node = rclpy.create_node('probe', context=ctx)
        self.pub = self.node.create_publisher(JointState, names.WHEEL_INPUTS, SIMULATION_CHAIN)
        self.seat, self.diag, self.logs = [], [], []
        self.node.create_subscription(Imu, names.SEAT_IMU, self.seat.append, SIMULATION_CHAIN)
        self.node.create_subscription(DiagnosticArray, names.DIAGNOSTICS, self.diag.append,
                                      STATUS)
        self.node.create_subscription(
            Log, '/rosout', lambda m: self.logs.append(m) if m.name == of else None,
            QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL))

    def send(self, stamp_ns: int, value: float = 0.01) -> None:
        seven = [value] * len(names.WHEEL_NAMES)
        self.pub.publish(joint_state(stamp_ns, 'base_link', names.WHEEL_NAMES, seven, seven))

    def stream_statuses(self) -> list[DiagnosticStatus]:
        return [s for msg in self.diag for s in msg.status if s.name == STREAM]


def _node_and_probe(ctx):
    dyn = DynamicsNode(context=ctx, parameter_overrides=[
        Parameter('preset', value='paper'), Parameter('idle_reset_s', value=0.0)])
    return dyn, Probe(ctx, dyn.get_logger().name)


def _matched(probe, dyn):
    return (probe.pub.get_subscription_count() > 0
            and dyn.diag_pub.get_subscription_count() > 0)


def test_disabled_live_comfort_is_logged_once_and_in_the_diagnostics():
    rate_hz = 100.0
    assert rate_hz < minimum_sample_rate('Wk')       # too slow for the Wk weighting
    with ros_context() as ctx:
        dyn, probe = _node_and_probe(ctx)
        with executor_with(ctx, dyn, probe.node) as ex:
            assert spin_until(ex, lambda: _matched(probe, dyn), 10.0)
            for k in range(20):
                probe.send(5_000_000_000 + int(k * 1e9 / rate_hz))
            assert spin_until(ex, lambda: len(probe.seat) == 20, 10.0)
            for _ in range(2):           # twice: the reason is logged once, reported each time
                before = len(probe.stream_statuses())
                dyn.publish_final_status()
                assert spin_until(ex, lambda n=before: len(probe.stream_statuses()) > n, 10.0)
            assert spin_until(ex, lambda: any('comfort' in m.msg for m in probe.logs), 10.0)
    reason = dyn.stream.comfort_disabled_reason
    assert reason is not None and '100.0 Hz' in reason
    for status in probe.stream_statuses()[-2:]:
        assert status.level == DiagnosticStatus.WARN
        assert _values(status)['comfort_disabled_reason'] == reason
    warnings = [m for m in probe.logs if 'comfort' in m.msg]
    assert len(warnings) == 1 and reason in warnings[0].msg
    assert warnings[0].level == Log.WARN


def test_comfort_at_a_usable_rate_is_not_reported_disabled():
    with ros_context() as ctx:
        dyn, probe = _node_and_probe(ctx)
        with executor_with(ctx, dyn, probe.node) as ex:
            assert spin_until(ex, lambda: _matched(probe, dyn), 10.0)
            for k in range(200):
                probe.send(5_000_000_000 + k * 1_000_000)          # 1 kHz
            assert spin_until(ex, lambda: len(probe.seat) == 200, 10.0)
            dyn.publish_final_status()
            assert spin_until(ex, lambda: probe.stream_statuses(), 10.0)
    status = probe.stream_statuses()[-1]
    assert 'comfort_disabled_reason' not in _values(status)
    assert status.level == DiagnosticStatus.OK


def test_a_status_after_a_sample_at_stamp_0_is_stamped_0():
    """Simulation time starts at 0: the status of a run whose last sample is at 0 carries
    that stamp, not the node clock's (the system clock here, about 1.8e18 ns).
    """
    with ros_context() as ctx:
        dyn, probe = _node_and_probe(ctx)
        with executor_with(ctx, dyn, probe.node) as ex:
            assert spin_until(ex, lambda: _matched(probe, dyn), 10.0)
            probe.send(0)
            assert spin_until(ex, lambda: len(probe.seat) == 1, 10.0)
            assert stamp_to_ns(probe.seat[0].header.stamp) == 0
            dyn.publish_final_status()
            assert spin_until(ex, lambda: probe.stream_statuses(), 10.0)
    stamps = [stamp_to_ns(msg.header.stamp) for msg in probe.diag
              if any(s.name == STREAM for s in msg.status)]
    assert stamps[-1] == 0
    assert np.isfinite(probe.seat[0].linear_acceleration.z)
