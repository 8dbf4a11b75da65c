"""Nodes started in a namespace (``--ros-args -r __ns:=/vehicle_2``) keep to it.

The terrain and dynamics executables run as their own processes under /vehicle_2 with
parameter files (``/**:`` keys, as the shipped ones): the terrain takes the file's values,
both publish under /vehicle_2/..., the dynamics node steps the namespaced terrain's samples
and serves /vehicle_2/dynamics/reset; nothing of theirs appears under the default namespace.
Only /clock and /diagnostics stay global (ROS convention).
"""
import os
import sys
from pathlib import Path

import rclpy
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import Imu, JointState

from afv_interfaces import names
from afv_interfaces.messages import diagnostic_values
from afv_interfaces.qos import SIMULATION_CHAIN, STATUS
from afv_interfaces.testing import LoggedProcess, executor_with, ros_context, spin_until

VENV_BIN = Path(sys.executable).parent
SRC = Path(__file__).resolve().parents[1] / 'src'
NAMESPACE = '/vehicle_2'
SPEED_KMH, RATE_HZ, DURATION_S = 25.0, 200.0, 2.0     # the file's values, not the defaults


def test_absolute_resolves_relative_names_in_a_namespace():
    assert names.absolute(names.WHEEL_INPUTS) == '/terrain/wheel_inputs'
    assert names.absolute(names.WHEEL_INPUTS, NAMESPACE) == '/vehicle_2/terrain/wheel_inputs'
    assert names.absolute(names.CLOCK, NAMESPACE) == '/clock'
    assert names.absolute(names.DIAGNOSTICS, NAMESPACE) == '/diagnostics'
    assert names.absolute(names.DYNAMICS_RESET, '/a/b/') == '/a/b/dynamics/reset'


def test_namespaced_processes_publish_under_their_namespace_with_their_file(tmp_path):
    terrain_file = tmp_path / 'terrain.yaml'
    terrain_file.write_text(yaml.safe_dump({'/**': {'ros__parameters': {
        'speed_kmh': SPEED_KMH, 'sample_rate_hz': RATE_HZ, 'duration_s': DURATION_S,
        'min_subscribers': 2, 'start_delay_s': 0.2, 'mode': 'realtime'}}}))
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    remap = ['-r', f'__ns:={NAMESPACE}']
    wheel_topic = names.absolute(names.WHEEL_INPUTS, NAMESPACE)
    seat_topic = names.absolute(names.SEAT_IMU, NAMESPACE)
    with ros_context() as ctx:
        probe = rclpy.create_node('namespace_probe', context=ctx)
        wheels, seat, status = [], [], []
        # The probe is in the default namespace: it names the namespaced topics absolutely.
        # The status first: once the terrain sees the wheel subscription, that one is matched.
        probe.create_subscription(DiagnosticArray, names.absolute(names.TERRAIN_STATUS,
                                                                  NAMESPACE),
                                  status.append, STATUS)
        probe.create_subscription(JointState, wheel_topic, wheels.append, SIMULATION_CHAIN)
        probe.create_subscription(Imu, seat_topic, seat.append, SIMULATION_CHAIN)
        stepped = []        # the dynamics node's own count, on the global /diagnostics

        def on_diagnostics(array):
            stepped.extend(int(diagnostic_values(s)['samples']) for s in array.status
                           if s.hardware_id == f'{NAMESPACE}/{names.NODE_DYNAMICS}'
                           and 'samples' in diagnostic_values(s))
        probe.create_subscription(DiagnosticArray, names.DIAGNOSTICS, on_diagnostics, STATUS)
        dynamics_file = SRC / 'afv_dynamics' / 'config' / 'dynamics.yaml'
        n = int(DURATION_S * RATE_HZ)
        with executor_with(ctx, probe) as ex, \
                LoggedProcess([VENV_BIN / 'dynamics_node', '--ros-args', *remap,
                               '--params-file', dynamics_file], env=env) as dynamics:
            # The terrain holds its stream for its two subscribers (the probe, the dynamics
            # node); the probe's seat subscription is matched before the terrain starts.
            assert spin_until(ex, lambda: probe.count_publishers(seat_topic) == 1, 60.0), \
                dynamics.text
            with LoggedProcess([VENV_BIN / 'terrain_node', '--ros-args', *remap,
                                '--params-file', terrain_file], env=env) as terrain:
                # evidence of the whole run: the dynamics node stepped every sample
                assert spin_until(ex, lambda: stepped and max(stepped) >= n, 120.0), (
                    len(wheels), len(seat), stepped, terrain.text, dynamics.text)
                _check_the_namespaced_graph(probe, n, wheels, seat, status, stepped)


def _check_the_namespaced_graph(probe, n, wheels, seat, status, stepped):
    wheel_topic = names.absolute(names.WHEEL_INPUTS, NAMESPACE)
    seat_topic = names.absolute(names.SEAT_IMU, NAMESPACE)
    assert seat, 'no seat output under /vehicle_2'
    assert max(stepped) == n and len(wheels) == n
    started = [diagnostic_values(s) | {'_name': s.name, '_hw': s.hardware_id}
               for a in status for s in a.status if s.message == 'started']
    assert started
    # the parameter file's values, read from what the terrain announces
    assert float(started[0]['speed_kmh']) == SPEED_KMH
    assert float(started[0]['sample_rate_hz']) == RATE_HZ
    assert started[0]['samples'] == str(n)
    assert started[0]['_name'] == names.NODE_TERRAIN
    assert started[0]['_hw'] == f'{NAMESPACE}/{names.NODE_TERRAIN}'   # fully qualified
    # who publishes what: the graph as the middleware sees it
    for topic, node in ((wheel_topic, names.NODE_TERRAIN), (seat_topic, names.NODE_DYNAMICS)):
        info = probe.get_publishers_info_by_topic(topic)
        assert [(i.node_name, i.node_namespace) for i in info] == [(node, NAMESPACE)]
    for topic in (names.WHEEL_INPUTS, names.SEAT_IMU, names.STATE):
        assert probe.get_publishers_info_by_topic(names.absolute(topic)) == [], topic
    services = dict(probe.get_service_names_and_types())
    assert services.get(names.absolute(names.DYNAMICS_RESET, NAMESPACE)) == [
        'std_srvs/srv/Trigger'], sorted(services)
    assert names.absolute(names.DYNAMICS_RESET) not in services
    nodes = set(probe.get_node_names_and_namespaces())
    assert {(names.NODE_TERRAIN, NAMESPACE), (names.NODE_DYNAMICS, NAMESPACE)} <= nodes
