"""dynamics_node: a run short of its announced count is reported incomplete; real-time lag.

The terrain is played by the test: it publishes the 'started' status (announced count,
mode) and the samples, so every expected count and injected lag is the test's own.
"""
import time

import numpy as np
import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.parameter import Parameter
from sensor_msgs.msg import Imu, JointState

from afv_dynamics.nodes.dynamics_node import LAG_STATUS, STREAM_STATUS, DynamicsNode
from afv_interfaces import names
from afv_interfaces.messages import (
    diagnostic_array,
    diagnostic_status,
    diagnostic_values,
    joint_state,
)
from afv_interfaces.qos import SIMULATION_CHAIN, STATUS, qos_for
from afv_interfaces.testing import executor_with, ros_context, spin_until

PERIOD_NS = 1_000_000       # 1 kHz
LAGS = (2.5 - np.array([2.5, 1.7, 0.8, 0.0, -0.8, -1.6, -2.7])) / 11.11


class FakeTerrain:
    """Publishes what terrain_node publishes; keeps what the dynamics node reports."""

    def __init__(self, ctx):
        self.node = rclpy.create_node('fake_terrain', context=ctx)
        self.wheels = self.node.create_publisher(JointState, names.WHEEL_INPUTS,
                                                 SIMULATION_CHAIN)
        self.status = self.node.create_publisher(DiagnosticArray, names.TERRAIN_STATUS,
                                                 qos_for(names.TERRAIN_STATUS))
        self.seat, self.diag, self.comfort = [], [], []
        self.node.create_subscription(Imu, names.SEAT_IMU, self.seat.append,
                                      SIMULATION_CHAIN)
        self.node.create_subscription(DiagnosticArray, names.DIAGNOSTICS,
                                      self.diag.append, STATUS)
        self.node.create_subscription(DiagnosticArray, names.COMFORT, self.comfort.append,
                                      STATUS)

    def matched(self) -> bool:
        return (self.wheels.get_subscription_count() > 0
                and self.status.get_subscription_count() > 0)

    def say(self, stamp_ns, message, **values):
        self.status.publish(diagnostic_array(stamp_ns, [diagnostic_status(
            'terrain_node', 'terrain', DiagnosticStatus.OK, message, values)]))

    def send(self, ex, t0_ns, count, first=0):
        t = np.arange(first, first + count) * PERIOD_NS * 1e-9
        arg = 17.45 * (t[:, None] - LAGS)
        disp, vel = 0.05 * np.sin(arg), 0.05 * 17.45 * np.cos(arg)
        for k in range(count):
            self.wheels.publish(joint_state(t0_ns + (first + k) * PERIOD_NS, 'base_link',
                                            names.WHEEL_NAMES, disp[k], vel[k]))
            if k % 50 == 0:
                ex.spin_once(timeout_sec=0.0)

    def statuses(self, name, source=None):
        """(level, message, values) of every status called ``name`` received so far."""
        return [(s.level, s.message, diagnostic_values(s))
                for array in (self.diag if source is None else source) for s in array.status
                if s.name == name]


@pytest.fixture
def graph(request):
    extra = getattr(request, 'param', [])
    with ros_context() as ctx:
        dyn = DynamicsNode(context=ctx, parameter_overrides=[
            Parameter('preset', value='paper'), *extra])
        terrain = FakeTerrain(ctx)
        with executor_with(ctx, dyn, terrain.node) as ex:
            assert spin_until(ex, terrain.matched, 10.0)
            yield ex, dyn, terrain


def _ended(terrain):
    return [s for s in terrain.statuses(STREAM_STATUS) if s[1].startswith('run ended')]


# Idle end after 0.3 s of silence, on simulation time with no /clock at all: the idle timer
# must run on the steady clock or it never fires.
IDLE_ON_SIM_TIME = [Parameter('idle_reset_s', value=0.3), Parameter('use_sim_time', value=True)]


@pytest.mark.parametrize('graph', [IDLE_ON_SIM_TIME], indirect=True)
def test_a_run_cut_short_ends_incomplete_with_a_warning_and_partial_comfort(graph):
    ex, dyn, terrain = graph
    t0 = 7_000_000_000
    terrain.say(t0, 'started', samples=6000, mode='fast')
    assert spin_until(ex, lambda: dyn.stream.completeness().samples_announced == 6000, 10.0)
    terrain.send(ex, t0, 300)              # then the terrain dies: no more samples, no 'done'
    assert spin_until(ex, lambda: _ended(terrain), 20.0), terrain.statuses(STREAM_STATUS)
    level, message, values = _ended(terrain)[-1]
    assert level == DiagnosticStatus.WARN
    assert '300 of 6000' in message and 'incomplete' in message
    assert values['complete'] == 'false' and values['samples_seen'] == '300'
    assert values['samples_announced'] == '6000' and values['terrain_done'] == 'false'
    assert len(terrain.seat) == 300
    assert spin_until(ex, lambda: any(m == 'incomplete' for _, m, _ in terrain.statuses(
        'dynamics: ISO 2631-1 Wk seat', terrain.comfort)), 10.0)
    level, _, figures = [s for s in terrain.statuses('dynamics: ISO 2631-1 Wk seat',
                                                     terrain.comfort)
                         if s[1] == 'incomplete'][-1]
    assert level == DiagnosticStatus.WARN and figures['complete'] == 'false'
    assert figures['samples_seen'] == '300' and figures['samples_announced'] == '6000'
    assert not any(m == 'final' for _, m, _ in terrain.statuses(
        'dynamics: ISO 2631-1 Wk seat', terrain.comfort))
    assert dyn.stream.counters.incomplete_runs == 1


@pytest.mark.parametrize('graph', [IDLE_ON_SIM_TIME], indirect=True)
def test_a_run_seen_in_full_ends_final_and_complete(graph):
    ex, dyn, terrain = graph
    t0 = 7_000_000_000
    terrain.say(t0, 'started', samples=300, mode='fast')
    assert spin_until(ex, lambda: dyn.stream.completeness().samples_announced == 300, 10.0)
    terrain.send(ex, t0, 300)
    terrain.say(t0 + 299 * PERIOD_NS, 'done', samples=300)
    assert spin_until(ex, lambda: _ended(terrain), 20.0), terrain.statuses(STREAM_STATUS)
    level, message, values = _ended(terrain)[-1]
    assert level == DiagnosticStatus.OK and message == 'run ended'
    assert values['complete'] == 'true' and values['samples_seen'] == '300'
    assert values['terrain_done'] == 'true'
    assert spin_until(ex, lambda: any(m == 'final' for _, m, _ in terrain.statuses(
        'dynamics: ISO 2631-1 Wk seat', terrain.comfort)), 10.0)
    assert dyn.stream.counters.incomplete_runs == 0


def _lag_statuses(terrain):
    return terrain.statuses(LAG_STATUS)


@pytest.mark.parametrize('graph', [[Parameter('max_lag_s', value=10.0)]], indirect=True)
def test_lagged_real_time_stamps_are_reported_behind(graph):
    """Samples stamped from 30 s before the wall clock: the lag of the latest lies between the
    test's wall clock when it made the stamps and at receipt, minus that stamp; past the
    10 s limit: WARN.
    """
    ex, dyn, terrain = graph
    injected_s = 30.0
    created_ns = time.time_ns()
    t0 = created_ns - int(injected_s * 1e9)
    terrain.say(t0, 'started', samples=200, mode='realtime')
    assert spin_until(ex, lambda: dyn.lag.applicable, 10.0)
    terrain.send(ex, t0, 200)
    assert spin_until(ex, lambda: any(level == DiagnosticStatus.WARN
                                      for level, _, _ in _lag_statuses(terrain)), 10.0)
    received_ns = time.time_ns()
    level, message, values = [s for s in _lag_statuses(terrain)
                              if s[0] == DiagnosticStatus.WARN][0]
    assert values['applicable'] == 'true' and values['behind'] == 'true'
    assert values['fell_behind'] == 'true'
    assert float(values['limit_s']) == 10.0
    latest_stamp_ns = t0 + (int(values['samples']) - 1) * PERIOD_NS
    # Published after this test made the stamps, and before it read the status.
    lower_s = (created_ns - latest_stamp_ns) * 1e-9
    assert lower_s <= float(values['current_s']) <= (received_ns - latest_stamp_ns) * 1e-9
    assert lower_s > 25.0
    assert float(values['max_s']) >= float(values['current_s'])
    assert int(values['over_limit']) == int(values['samples'])
    assert 'not keeping real time' in message


@pytest.mark.parametrize('graph', [[Parameter('max_lag_s', value=10.0),
                                     Parameter('comfort_period_s', value=0.05)]], indirect=True)
def test_simulation_time_stamps_have_no_lag_to_report(graph):
    """The same old stamps, announced as fast mode (simulation time): not applicable."""
    ex, dyn, terrain = graph
    t0 = time.time_ns() - 30 * 10**9
    terrain.say(t0, 'started', samples=200, mode='fast')
    assert spin_until(ex, lambda: dyn.stream.completeness().samples_announced == 200, 10.0)
    terrain.send(ex, t0, 200)
    # Periodic statuses every 50 ms of input time: three of them in 200 samples.
    assert spin_until(ex, lambda: len(_lag_statuses(terrain)) >= 3, 10.0)
    for level, message, values in _lag_statuses(terrain):
        assert level == DiagnosticStatus.OK and values['applicable'] == 'false'
        assert 'simulation time' in values['reason'] and 'not applicable' in message
