"""A terrain killed mid-run: the dynamics node reports the run incomplete, never final.

terrain_node runs as its own process (realtime, 30 s announced); the dynamics node runs in
the test's process with a probe. Once the probe has N seat outputs (the dynamics node has
stepped N samples) the terrain gets SIGKILL: no more samples, no 'done'. The dynamics node's
idle timeout then ends the run, which must say WARN, samples seen/announced, and mark its
comfort figures partial. The announced count is the test's own: duration x rate.
"""
import os
import signal
import subprocess
import sys
from pathlib import Path

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.parameter import Parameter
from sensor_msgs.msg import Imu

from afv_dynamics.nodes.dynamics_node import STREAM_STATUS, DynamicsNode
from afv_interfaces import names
from afv_interfaces.messages import diagnostic_values
from afv_interfaces.qos import SIMULATION_CHAIN, STATUS
from afv_interfaces.testing import executor_with, ros_context, spin_until

VENV_BIN = Path(sys.executable).parent
DURATION_S, RATE_HZ = 30.0, 1000.0
SEEN_BEFORE_KILL = 300
SEAT_COMFORT = 'dynamics: ISO 2631-1 Wk seat'


def _statuses(arrays, name):
    return [(s.level, s.message, diagnostic_values(s)) for a in arrays for s in a.status
            if s.name == name]


def test_a_killed_terrain_leaves_an_incomplete_run_not_a_final_one():
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    with ros_context() as ctx:
        dynamics = DynamicsNode(context=ctx, parameter_overrides=[
            Parameter('idle_reset_s', value=0.5)])
        probe = rclpy.create_node('kill_probe', context=ctx)
        seat, diag, comfort = [], [], []
        probe.create_subscription(Imu, names.SEAT_IMU, seat.append, SIMULATION_CHAIN)
        probe.create_subscription(DiagnosticArray, names.DIAGNOSTICS, diag.append,
                                  STATUS)
        probe.create_subscription(DiagnosticArray, names.COMFORT, comfort.append,
                                  STATUS)
        with executor_with(ctx, dynamics, probe) as ex:
            # min_subscribers=1: the dynamics node's wheel-input subscription (the probe
            # listens to its outputs only), so the terrain streams once it has matched.
            terrain = subprocess.Popen(
                [str(VENV_BIN / 'terrain_node'), '--ros-args', '-p', f'duration_s:={DURATION_S}',
                 '-p', f'sample_rate_hz:={RATE_HZ}', '-p', 'mode:=realtime',
                 '-p', 'min_subscribers:=1', '-p', 'start_delay_s:=0.2'],
                env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
            try:
                assert spin_until(ex, lambda: len(seat) >= SEEN_BEFORE_KILL
                                  or terrain.poll() is not None, 60.0), 'no seat output'
                assert terrain.poll() is None, terrain.stderr.read().decode()
                terrain.send_signal(signal.SIGKILL)
                terrain.wait(timeout=10)
            finally:
                if terrain.poll() is None:
                    terrain.kill()
                    terrain.wait(timeout=10)
                terrain.stderr.close()

            def ended():
                return [s for s in _statuses(diag, STREAM_STATUS)
                        if s[1].startswith('run ended')]
            assert spin_until(ex, ended, 30.0), _statuses(diag, STREAM_STATUS)[-3:]
            level, message, values = ended()[-1]
            seen = int(values['samples_seen'])
            # Every sample the node stepped was published: the probe gets them all.
            assert spin_until(ex, lambda: len(seat) == seen, 10.0), (len(seat), seen)
            assert spin_until(ex, lambda: any(m == 'incomplete' for _, m, _ in
                                              _statuses(comfort, SEAT_COMFORT)), 10.0)
    announced = round(DURATION_S * RATE_HZ)
    assert SEEN_BEFORE_KILL <= seen < announced
    assert level == DiagnosticStatus.WARN, message
    assert f'{seen} of {announced}' in message and 'incomplete' in message
    assert values['complete'] == 'false' and values['samples_announced'] == str(announced)
    assert values['terrain_done'] == 'false' and values['gaps'] == '0'
    assert values['incomplete_runs'] == '1'
    final_comfort = [s for s in _statuses(comfort, SEAT_COMFORT) if s[1] != 'running']
    assert [m for _, m, _ in final_comfort] == ['incomplete'], final_comfort
    level, _, figures = final_comfort[0]
    assert level == DiagnosticStatus.WARN and figures['complete'] == 'false'
    assert figures['samples_seen'] == str(seen)
    assert figures['samples_announced'] == str(announced)
