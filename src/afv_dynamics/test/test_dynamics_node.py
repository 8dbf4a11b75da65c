"""dynamics_node in-process: outputs equal the batch model; bad input is reported, not used."""

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.parameter import Parameter
from sensor_msgs.msg import Imu, JointState
from std_srvs.srv import Trigger

from afv_dynamics.model import build_model, load_preset, simulate
from afv_dynamics.nodes.dynamics_node import RESET_SERVICE, DynamicsNode
from afv_interfaces import names
from afv_interfaces.messages import diagnostic_values, joint_state, stamp_to_ns
from afv_interfaces.qos import LATCHED, SIMULATION_CHAIN, STATUS, qos_for
from afv_interfaces.testing import executor_with, ros_context, spin_until

RATE = 1000.0
LAGS = (2.5 - np.array([2.5, 1.7, 0.8, 0.0, -0.8, -1.6, -2.7])) / 11.11


def _road(n, t0_ns=5_000_000_000):
    t = np.arange(n) / RATE
    arg = 17.45 * (t[:, None] - LAGS)
    return t0_ns + np.arange(n) * 1_000_000, 0.05 * np.sin(arg), 0.05 * 17.45 * np.cos(arg)


class Probe:
    """A test node: publishes wheel inputs, collects what the dynamics node says."""

    def __init__(self, ctx):
        import rclpy
        self.node = rclpy.create_node('probe', context=ctx)
        self.pub = self.node.create_publisher(JointState, names.WHEEL_INPUTS,
                                              SIMULATION_CHAIN)
        self.seat, self.diag = [], []
        self.node.create_subscription(Imu, names.SEAT_IMU, self.seat.append,
                                      SIMULATION_CHAIN)
        self.node.create_subscription(DiagnosticArray, names.DIAGNOSTICS,
                                      self.diag.append, STATUS)

    def send(self, stamp_ns, disp, vel, names=names.WHEEL_NAMES):
        self.pub.publish(joint_state(stamp_ns, 'base_link', names, disp, vel))


@pytest.fixture
def graph():
    with ros_context() as ctx:
        dyn = DynamicsNode(context=ctx, parameter_overrides=[
            Parameter('preset', value='paper'), Parameter('idle_reset_s', value=0.0)])
        probe = Probe(ctx)
        with executor_with(ctx, dyn, probe.node) as ex:
            assert spin_until(ex, lambda: probe.pub.get_subscription_count() > 0, 5.0)
            yield ex, dyn, probe


def test_seat_acceleration_equals_the_offline_batch(graph):
    ex, dyn, probe = graph
    stamps, disp, vel = _road(400)
    for k in range(len(stamps)):
        probe.send(int(stamps[k]), disp[k], vel[k])
        if k % 50 == 0:
            ex.spin_once(timeout_sec=0.0)
    assert spin_until(ex, lambda: len(probe.seat) == len(stamps), 10.0)
    got = np.array([m.linear_acceleration.z for m in probe.seat])
    got_stamps = np.array([stamp_to_ns(m.header.stamp) for m in probe.seat])
    np.testing.assert_array_equal(got_stamps, stamps)
    ref = simulate(build_model(load_preset('paper')), (stamps - stamps[0]) * 1e-9, disp, vel)
    expected = ref.output('seat.acceleration')
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9 * np.abs(expected).max())
    assert probe.seat[0].orientation_covariance[0] == -1.0


def test_backwards_stamp_is_rejected_and_a_gap_is_reported(graph):
    ex, dyn, probe = graph
    stamps, disp, vel = _road(20)
    for k in range(10):
        probe.send(int(stamps[k]), disp[k], vel[k])
    probe.send(int(stamps[5]), disp[5], vel[5])          # goes backwards
    probe.send(int(stamps[19]), disp[19], vel[19])       # skips 9 samples: a gap
    probe.send(int(stamps[19]), disp[19], [np.nan] * 7, names=names.WHEEL_NAMES)  # NaN
    probe.send(int(stamps[19]) + 10**6, disp[19], vel[19], names=['a'] * 7)        # bad names
    assert spin_until(ex, lambda: dyn.stream.counters.rejected_messages == 2, 10.0)
    counters = dyn.stream.counters
    assert counters.backwards_stamps == 1 and counters.gaps == 1
    assert counters.samples == 11                          # 10 + the one after the gap
    assert len(probe.seat) == 11
    assert spin_until(ex, lambda: any(
        diagnostic_values(d.status[0]).get('gaps') == '1' for d in probe.diag), 5.0)


def test_bad_parameter_updates_are_rejected_and_the_node_keeps_running(graph):
    ex, dyn, probe = graph
    for name, value in (('preset', 'no-such-preset'), ('seat_damping_n_s_per_m', -3.0),
                        ('input_mode', 'sideways'), ('gap_factor', 0.5)):
        result = dyn.set_parameters([Parameter(name, value=value)])[0]
        assert not result.successful and result.reason, name
    assert dyn.get_parameter('preset').value == 'paper'
    stamps, disp, vel = _road(5)
    for k in range(5):
        probe.send(int(stamps[k]), disp[k], vel[k])
    assert spin_until(ex, lambda: len(probe.seat) == 5, 10.0)


def test_seat_parameters_apply_at_the_next_run(graph):
    ex, dyn, probe = graph
    stamps, disp, vel = _road(60)
    assert dyn.set_parameters([Parameter('seat_stiffness_n_per_m', value=40000.0)])[0].successful
    for k in range(30):
        probe.send(int(stamps[k]), disp[k], vel[k])
    assert spin_until(ex, lambda: len(probe.seat) == 30, 10.0)
    client = probe.node.create_client(Trigger, RESET_SERVICE)
    assert client.wait_for_service(timeout_sec=5.0)
    future = client.call_async(Trigger.Request())
    assert spin_until(ex, future.done, 5.0) and future.result().success
    for k in range(30, 60):
        probe.send(int(stamps[k]), disp[k], vel[k])
    assert spin_until(ex, lambda: len(probe.seat) == 60, 10.0)
    model_a = build_model(load_preset('paper'))
    model_b = build_model(load_preset('paper').with_seat(stiffness=40000.0))
    t = (stamps - stamps[0]) * 1e-9
    first = simulate(model_a, t[:30], disp[:30], vel[:30]).output('seat.acceleration')
    second = simulate(model_b, t[30:] - t[30], disp[30:], vel[30:]).output('seat.acceleration')
    got = np.array([m.linear_acceleration.z for m in probe.seat])
    np.testing.assert_allclose(got, np.r_[first, second], atol=1e-9 * np.abs(got).max())


def _rosout_of(node, of) -> list[str]:
    """The log lines of node ``of`` as they reach /rosout, collected by ``node``."""
    from rcl_interfaces.msg import Log
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    logs: list[str] = []
    node.create_subscription(
        Log, '/rosout', lambda m: logs.append(m.msg) if m.name == of.get_name() else None,
        QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                   durability=DurabilityPolicy.TRANSIENT_LOCAL))
    return logs


def test_optimiser_result_is_picked_up_when_asked(graph):
    """Each result is delivered before the next is sent (the topic is latched, depth 1):
    evidence of delivery is the node's own log line on /rosout.
    """
    import json

    from std_msgs.msg import String
    ex, dyn, probe = graph
    logs = _rosout_of(probe.node, dyn)
    assert dyn.set_parameters([Parameter('use_optimiser_result', value=True)])[0].successful
    pub = probe.node.create_publisher(String, names.SEAT_PARAMETERS, LATCHED)
    before = dyn.get_parameter('seat_stiffness_n_per_m').value

    def deliver(payload: str, log_text: str) -> None:
        seen = len(logs)
        pub.publish(String(data=payload))
        assert spin_until(ex, lambda: any(log_text in m for m in logs[seen:]), 10.0), logs

    deliver(json.dumps({'status': 'error', 'seat_stiffness': 1.0}), "status 'error'")
    # an error carries no seat: still the preset's (not set)
    assert before is None
    assert dyn.get_parameter('seat_stiffness_n_per_m').value is None
    pub.publish(String(data=json.dumps({'status': 'done', 'seat_stiffness': 42000.0,
                                        'seat_damping': 900.0})))
    assert spin_until(
        ex, lambda: dyn.get_parameter('seat_stiffness_n_per_m').value == 42000.0, 5.0)
    assert dyn.get_parameter('seat_damping_n_s_per_m').value == 900.0
    deliver('{not json', 'not usable JSON')                          # logged, node alive
    deliver(json.dumps({'status': 'done', 'seat_damping': -5.0}), 'optimiser result rejected')
    assert dyn.get_parameter('seat_damping_n_s_per_m').value == 900.0


def test_same_inputs_give_bit_identical_outputs_whatever_the_timing(graph):
    """The sequence once in one burst, once trickled with pauses: identical bits."""
    import time
    ex, dyn, probe = graph
    client = probe.node.create_client(Trigger, RESET_SERVICE)
    assert client.wait_for_service(timeout_sec=5.0)
    stamps, disp, vel = _road(200)
    runs = []
    for paced in (False, True):
        future = client.call_async(Trigger.Request())
        assert spin_until(ex, future.done, 5.0)
        probe.seat.clear()
        for k in range(len(stamps)):
            probe.send(int(stamps[k]), disp[k], vel[k])
            if paced and k % 7 == 0:
                time.sleep(0.003)
                ex.spin_once(timeout_sec=0.0)
        assert spin_until(ex, lambda: len(probe.seat) == len(stamps), 10.0)
        runs.append(np.array([m.linear_acceleration.z for m in probe.seat]))
    assert runs[0].tobytes() == runs[1].tobytes()


def test_config_file_holds_the_declared_defaults():
    from pathlib import Path

    import yaml

    from afv_dynamics.settings import ModelSettings
    from afv_interfaces.specs import fields
    path = Path(__file__).resolve().parents[1] / 'config' / 'dynamics.yaml'
    values = yaml.safe_load(path.read_text())['/**']['ros__parameters']
    optional = [f.name for f in fields(ModelSettings) if f.optional]
    assert optional and not set(optional) & set(values)     # left out: the preset's value
    with ros_context() as ctx:
        node = DynamicsNode(context=ctx)
        try:
            declared = {name: node.get_parameter(name).value for name in [*values, *optional]}
        finally:
            node.destroy_node()
    for name, value in values.items():
        assert declared[name] == value, name
    assert all(declared[name] is None for name in optional)      # declared without a value


def _expected_seat(preset_params, stamps, disp, vel):
    t = (np.asarray(stamps) - stamps[0]) * 1e-9
    return simulate(build_model(preset_params), t, disp, vel).output('seat.acceleration')


def test_a_new_run_at_another_rate_learns_its_period(graph):
    """1 kHz, reset, then 500 Hz: no false gaps, each run equals its own offline run."""
    ex, dyn, probe = graph
    client = probe.node.create_client(Trigger, RESET_SERVICE)
    assert client.wait_for_service(timeout_sec=5.0)
    stamps, disp, vel = _road(100)
    for k in range(100):
        probe.send(int(stamps[k]), disp[k], vel[k])
    assert spin_until(ex, lambda: len(probe.seat) == 100, 10.0)
    future = client.call_async(Trigger.Request())
    assert spin_until(ex, future.done, 5.0)
    slow = stamps[-1] + 10**9 + np.arange(100) * 2_000_000          # 500 Hz
    t = (slow - slow[0]) * 1e-9
    arg = 17.45 * (t[:, None] - LAGS)
    slow_disp, slow_vel = 0.05 * np.sin(arg), 0.05 * 17.45 * np.cos(arg)
    for k in range(100):
        probe.send(int(slow[k]), slow_disp[k], slow_vel[k])
    assert spin_until(ex, lambda: len(probe.seat) == 200, 10.0)
    assert dyn.stream.counters.gaps == 0
    got = np.array([m.linear_acceleration.z for m in probe.seat])
    params = load_preset('paper')
    expected = np.r_[_expected_seat(params, stamps, disp, vel),
                     _expected_seat(params, slow, slow_disp, slow_vel)]
    np.testing.assert_allclose(got, expected, atol=1e-9 * np.abs(expected).max())
    assert dyn.stream.comfort_disabled_reason is None


def test_terrain_restart_starts_a_new_run_from_rest(graph):
    from afv_interfaces.messages import diagnostic_array, diagnostic_status
    ex, dyn, probe = graph
    status_pub = probe.node.create_publisher(DiagnosticArray, names.TERRAIN_STATUS,
                                             qos_for(names.TERRAIN_STATUS))
    assert spin_until(ex, lambda: status_pub.get_subscription_count() > 0, 5.0)
    stamps, disp, vel = _road(120)
    for k in range(60):
        probe.send(int(stamps[k]), disp[k], vel[k])
    assert spin_until(ex, lambda: len(probe.seat) == 60, 10.0)
    # The terrain restarts: its 'started' status carries the first stamp of the new run.
    # Send the next samples only once the node has taken it (its log line says so).
    logs = _rosout_of(probe.node, dyn)
    status_pub.publish(diagnostic_array(int(stamps[60]), [diagnostic_status(
        'terrain', 'terrain', DiagnosticStatus.OK, 'started', {})]))
    assert spin_until(ex, lambda: any('terrain started a new run' in m for m in logs), 10.0)
    for k in range(60, 120):
        probe.send(int(stamps[k]), disp[k], vel[k])
    assert spin_until(ex, lambda: len(probe.seat) == 120, 10.0)
    got = np.array([m.linear_acceleration.z for m in probe.seat])
    params = load_preset('paper')
    expected = np.r_[_expected_seat(params, stamps[:60], disp[:60], vel[:60]),
                     _expected_seat(params, stamps[60:], disp[60:], vel[60:])]
    np.testing.assert_allclose(got, expected, atol=1e-9 * np.abs(expected).max())
    assert dyn.stream.counters.runs == 2
