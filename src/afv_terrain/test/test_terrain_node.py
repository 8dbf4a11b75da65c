"""Terrain node in-process: messages, stamps and values against the core; /clock; parameters;
the pacer's answers as the node carries them out (afv_terrain.pacing is tested on its own).
"""
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import rclpy
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.clock import ClockType
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from afv_dynamics.model.params import load_preset
from afv_interfaces import names
from afv_interfaces.qos import CLOCK_QOS, SIMULATION_CHAIN, STATUS
from afv_interfaces.specs import fields
from afv_interfaces.testing import executor_with, ros_context, spin_until
from afv_terrain.node_settings import TerrainNodeSettings
from afv_terrain.nodes.terrain_node import TerrainNode
from afv_terrain.pacing import Throttle
from afv_terrain.profiles import make_profile
from afv_terrain.run import TerrainSettings
from afv_terrain.wheels import sample_wheel_inputs

NAMES = [f'wheel_{i}' for i in range(1, 8)]


def nanoseconds(stamp):
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class Listener:
    """Subscriptions on a separate node of the same context; keeps everything it gets."""

    def __init__(self, ctx):
        self.node = rclpy.create_node('terrain_listener', context=ctx)
        self.wheels, self.clock, self.status = [], [], []
        self.received_ns = []           # system time at which each wheel input arrived
        self.node.create_subscription(JointState, names.WHEEL_INPUTS, self._on_wheels,
                                      SIMULATION_CHAIN)
        self.node.create_subscription(Clock, names.CLOCK, self.clock.append, CLOCK_QOS)
        self.node.create_subscription(DiagnosticArray, names.TERRAIN_STATUS, self.status.append,
                                      STATUS)

    def _on_wheels(self, message):
        self.received_ns.append(time.time_ns())
        self.wheels.append(message)

    def status_values(self, message):
        return [{kv.key: kv.value for kv in s.status[0].values}
                for s in self.status if s.status[0].message == message]


def overrides(**values):
    return [Parameter(name, value=value) for name, value in values.items()]


def test_fast_run_matches_the_core_batch():
    rate, duration = 500.0, 0.4
    with ros_context() as ctx:
        listener = Listener(ctx)
        node = TerrainNode(context=ctx, parameter_overrides=overrides(
            profile='paper-track', mode='fast', sample_rate_hz=rate, duration_s=duration,
            start_delay_s=0.3, fast_batch=20, fast_period_s=0.005))
        with executor_with(ctx, node, listener.node) as ex:
            assert spin_until(ex, lambda: node.done and len(listener.wheels) >= 200
                              and listener.status_values('done'), timeout=20.0)
            spin_until(ex, lambda: False, timeout=0.2)           # nothing more may arrive
    wheels = listener.wheels
    assert len(wheels) == 200
    assert all(m.name == NAMES and m.header.frame_id == names.FRAME_CHASSIS and not m.effort
               for m in wheels)
    stamps = np.array([nanoseconds(m.header.stamp) for m in wheels])
    np.testing.assert_allclose(stamps - stamps[0], np.arange(200) * 1e9 / rate, atol=1.0)
    assert stamps[0] == 0                                        # fast mode: sim time from 0
    expected = sample_wheel_inputs(make_profile('paper-track'),
                                   load_preset('plausible').vehicle.wheel_positions,
                                   40.0 / 3.6, duration, rate)
    np.testing.assert_allclose([m.position for m in wheels], expected.displacement, atol=1e-12)
    np.testing.assert_allclose([m.velocity for m in wheels], expected.velocity, atol=1e-12)
    # /clock advances with the samples and ends at the last stamp
    clock = np.array([nanoseconds(c.clock) for c in listener.clock])
    assert len(clock) >= 200 // 20 and np.all(np.diff(clock) > 0)
    assert clock[-1] == stamps[-1]
    started, = listener.status_values('started')
    # The announced count (duration x rate, the dynamics node's completeness reference)
    # and the mode (whether stamps are wall-clock times) are what the run then did.
    assert started['samples'] == '200' == str(round(duration * rate))
    assert started['mode'] == 'fast'
    assert float(started['lag_wheel_2']) == pytest.approx(0.072, abs=5e-4)
    assert float(started['lag_wheel_5']) == pytest.approx(0.297, abs=5e-4)
    done, = listener.status_values('done')
    assert done['samples'] == '200' and done['profile'] == 'paper-track'
    assert float(done['duration']) == pytest.approx(duration)
    assert float(done['speed']) == pytest.approx(40.0 / 3.6)
    assert listener.status[-1].status[0].level == b'\x00'       # OK


def test_bad_updates_are_rejected_and_streaming_goes_on():
    with ros_context() as ctx:
        listener = Listener(ctx)
        node = TerrainNode(context=ctx, parameter_overrides=overrides(
            profile='sinusoid', duration_s=0.0, sample_rate_hz=200.0, realtime_batch=4,
            start_delay_s=0.2))
        with executor_with(ctx, node, listener.node) as ex:
            assert spin_until(ex, lambda: len(listener.wheels) >= 10, timeout=10.0)
            for name, value, words in (('speed_kmh', -5.0, ''), ('profile', 'cobbles', 'cobbles'),
                                       ('road_class', 'Z', 'road_class'),
                                       ('mode', 'warp', 'mode'), ('speed_kmh', 0.0, 'speed')):
                result, = node.set_parameters([Parameter(name, value=value)])
                assert not result.successful and result.reason and words in result.reason
            assert node.get_parameter('speed_kmh').value == 40.0
            assert node.get_parameter('profile').value == 'sinusoid'
            count = len(listener.wheels)
            assert spin_until(ex, lambda: len(listener.wheels) >= count + 10, timeout=10.0)
            assert not node.done
            # a good update restarts the stream at the new speed; time keeps going forward
            result, = node.set_parameters([Parameter('speed_kmh', value=20.0)])
            assert result.successful
            assert spin_until(ex, lambda: len(listener.status_values('started')) == 2, timeout=10.0)
            count = len(listener.wheels)
            assert spin_until(ex, lambda: len(listener.wheels) >= count + 5, timeout=10.0)
    assert float(listener.status_values('started')[1]['speed']) == pytest.approx(20.0 / 3.6)
    assert [v['samples'] for v in listener.status_values('started')] == ['endless'] * 2
    stamps = np.array([nanoseconds(m.header.stamp) for m in listener.wheels])
    assert np.all(np.diff(stamps) > 0)


def test_bad_start_configuration_raises():
    with ros_context() as ctx:
        with pytest.raises(ValueError, match='cobbles'):
            TerrainNode(context=ctx, parameter_overrides=overrides(profile='cobbles'))


CONFIG = Path(__file__).resolve().parents[1] / 'config' / 'terrain.yaml'


def test_config_file_holds_the_declared_defaults():
    declared = {f.name: list(f.default) if f.sequence else f.default
                for cls in (TerrainNodeSettings, TerrainSettings) for f in fields(cls)}
    assert yaml.safe_load(CONFIG.read_text())['/**']['ros__parameters'] == declared


def test_main_runs_a_fast_pass_and_exits():
    """The console entry point with the packaged parameter file; exits by itself when done."""
    env = {**os.environ, 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}
    command = [sys.executable, '-m', 'afv_terrain.nodes.terrain_node', '--ros-args',
               '--params-file', str(CONFIG), '-p', 'mode:=fast', '-p', 'duration_s:=0.05',
               '-p', 'start_delay_s:=0.0', '-p', 'exit_when_done:=true']
    completed = subprocess.run(command, env=env, capture_output=True, text=True, timeout=60)
    assert completed.returncode == 0, completed.stderr
    assert 'run complete: 50 samples' in completed.stderr + completed.stdout
    bad = subprocess.run(command + ['-p', 'profile:=cobbles'], env=env, capture_output=True,
                         text=True, timeout=60)
    assert bad.returncode == 2 and 'cobbles' in bad.stderr   # bad input: exit 2, one line
    assert 'Traceback' not in bad.stderr


def test_streams_on_sim_time_without_any_clock():
    """use_sim_time and no /clock publisher (realtime mode publishes none): the start and
    pacing timers run on the steady clock, so the stream still starts and flows.
    """
    with ros_context() as ctx:
        listener = Listener(ctx)
        node = TerrainNode(context=ctx, parameter_overrides=overrides(
            use_sim_time=True, mode='realtime', duration_s=0.05, start_delay_s=0.1))
        with executor_with(ctx, node, listener.node) as ex:
            assert spin_until(ex, lambda: node.done and len(listener.wheels) == 50, timeout=20.0)
    assert not listener.clock
    assert listener.status_values('started')[0]['samples'] == '50'


def _stamps(messages):
    return np.array([nanoseconds(m.header.stamp) for m in messages], dtype=np.int64)


def test_realtime_sends_no_sample_before_its_stamp():
    """Real time, default tick (one sample): each sample arrives after its stamp (its due time
    on the same system clock), the stamps are t0 + k / rate, and the run ends at its count.
    """
    rate = 1000.0
    with ros_context() as ctx:
        listener = Listener(ctx)
        node = TerrainNode(context=ctx, parameter_overrides=overrides(
            mode='realtime', duration_s=0.2, sample_rate_hz=rate, start_delay_s=0.1))
        assert node.get_parameter('realtime_batch').value == 1
        with executor_with(ctx, node, listener.node) as ex:
            assert spin_until(ex, lambda: node.done and len(listener.wheels) == 200
                              and listener.status_values('done'), timeout=20.0)
    stamps = _stamps(listener.wheels)
    np.testing.assert_array_equal(stamps - stamps[0], np.round(np.arange(200) * 1e9 / rate))
    assert np.all(np.array(listener.received_ns) >= stamps)
    assert listener.status_values('done')[0]['samples'] == '200'


def test_timers_run_on_the_steady_clock():
    """Start, pacing (both modes) and retimed pacing timers: all on the steady clock, even
    with use_sim_time (a ROS-clock timer would wait for a /clock that nothing publishes).
    """
    with ros_context() as ctx:
        node = TerrainNode(context=ctx, parameter_overrides=overrides(
            use_sim_time=True, mode='realtime', duration_s=0.0, profile='sinusoid',
            start_delay_s=0.1))
        clocks = []
        with executor_with(ctx, node) as ex:
            clocks += [t.clock.clock_type for t in node.timers]          # the start timer
            assert spin_until(ex, lambda: node.samples_published >= 5, timeout=20.0)
            clocks += [t.clock.clock_type for t in node.timers]          # realtime pacing
            node.set_parameters([Parameter('realtime_batch', value=3)])
            assert spin_until(ex, lambda: {t.timer_period_ns for t in node.timers}
                              == {3_000_000}, timeout=20.0)
            clocks += [t.clock.clock_type for t in node.timers]          # retimed
            node.set_parameters([Parameter('mode', value='fast')])
            assert spin_until(ex, lambda: node.pacer.mode == 'fast'
                              and node.samples_published >= 5, timeout=20.0)
            clocks += [t.clock.clock_type for t in node.timers]          # fast pacing
    assert len(clocks) == 4 and set(clocks) == {ClockType.STEADY_TIME}


def test_a_throttle_change_keeps_the_run_going():
    """realtime_batch changed mid-run: no restart, the same stamps grid, the new tick."""
    rate = 500.0
    with ros_context() as ctx:
        listener = Listener(ctx)
        node = TerrainNode(context=ctx, parameter_overrides=overrides(
            mode='realtime', profile='sinusoid', duration_s=0.0, sample_rate_hz=rate,
            start_delay_s=0.1))
        with executor_with(ctx, node, listener.node) as ex:
            assert spin_until(ex, lambda: len(listener.wheels) >= 10, timeout=20.0)
            result, = node.set_parameters([Parameter('realtime_batch', value=5)])
            assert result.successful
            count = len(listener.wheels)
            assert spin_until(ex, lambda: len(listener.wheels) >= count + 20, timeout=20.0)
            assert node.pacer.tick_period_s == pytest.approx(5 / rate)
            assert [t.timer_period_ns for t in node.timers] == [10_000_000]
            result, = node.set_parameters([Parameter('realtime_batch', value=0)])
            assert not result.successful and 'realtime_batch' in result.reason
    assert len(listener.status_values('started')) == 1
    stamps = _stamps(listener.wheels)
    np.testing.assert_array_equal(np.diff(stamps), 2_000_000)      # one grid, no gap


def test_a_restart_on_a_clock_that_stands_still_keeps_stamps_forward():
    """use_sim_time in real time with no /clock: the node clock reads 0 at every start, yet a
    restarted run's stamps go on after the last one (so the dynamics node rejects none).
    """
    with ros_context() as ctx:
        listener = Listener(ctx)
        node = TerrainNode(context=ctx, parameter_overrides=overrides(
            use_sim_time=True, mode='realtime', profile='sinusoid', duration_s=0.0,
            start_delay_s=0.1))
        with executor_with(ctx, node, listener.node) as ex:
            assert spin_until(ex, lambda: len(listener.wheels) >= 10, timeout=20.0)
            node.set_parameters([Parameter('speed_kmh', value=20.0)])
            assert spin_until(ex, lambda: len(listener.status_values('started')) == 2,
                              timeout=20.0)
            count = len(listener.wheels)
            assert spin_until(ex, lambda: len(listener.wheels) >= count + 10, timeout=20.0)
    stamps = _stamps(listener.wheels)
    assert stamps[0] == 0 and np.all(np.diff(stamps) > 0)


def test_throttle_descriptors_are_the_pacing_table():
    with ros_context() as ctx:
        node = TerrainNode(context=ctx, parameter_overrides=overrides(start_delay_s=60.0))
        try:
            for f in fields(Throttle):
                descriptor = node.describe_parameter(f.name)
                ranges = (descriptor.integer_range if f.kind is int
                          else descriptor.floating_point_range)
                assert [(r.from_value, r.to_value) for r in ranges] == [(f.spec.minimum,
                                                                         f.spec.maximum)]
        finally:
            node.destroy_node()


def test_a_late_joiner_gets_the_current_run_status():
    """terrain/status is latched: a subscriber made during the run gets 'started', one made
    after its end 'started' and 'done' (as ``ros2 topic echo --once``, which takes the
    publisher's durability); a volatile subscriber still matches the publisher.
    """
    from afv_interfaces.qos import qos_for
    with ros_context() as ctx:
        node = TerrainNode(context=ctx, parameter_overrides=overrides(
            mode='realtime', profile='sinusoid', duration_s=0.5, sample_rate_hz=200.0,
            start_delay_s=0.05))
        late = rclpy.create_node('late_status', context=ctx)
        during, after, volatile = [], [], []
        with executor_with(ctx, node, late) as ex:
            assert spin_until(ex, lambda: node.samples_published > 0, timeout=20.0)
            late.create_subscription(DiagnosticArray, names.TERRAIN_STATUS, during.append,
                                     qos_for(names.TERRAIN_STATUS))
            volatile_sub = late.create_subscription(DiagnosticArray, names.TERRAIN_STATUS,
                                                    volatile.append, STATUS)
            assert spin_until(ex, lambda: during, timeout=20.0)
            assert [m.status[0].message for m in during] == [names.RUN_STARTED]
            assert spin_until(ex, lambda: node.done, timeout=20.0)
            late.create_subscription(DiagnosticArray, names.TERRAIN_STATUS, after.append,
                                     qos_for(names.TERRAIN_STATUS))
            assert spin_until(ex, lambda: len(after) == 2 and len(during) == 2, timeout=20.0)
            assert volatile_sub.get_publisher_count() == 1     # compatible, without history
    assert [m.status[0].message for m in after] == [names.RUN_STARTED, names.RUN_DONE]
    assert [m.status[0].message for m in volatile] == [names.RUN_DONE]


def test_the_nodes_own_parameters_are_its_spec_and_follow_a_set():
    """start_delay_s, min_subscribers, ... come from TerrainNodeSettings: the descriptor is
    the spec's, a value out of range is refused naming it, and an accepted set is what the
    node then reads (its typed settings, refreshed after the set).
    """
    from afv_interfaces.specs import help_text
    with ros_context() as ctx:
        node = TerrainNode(context=ctx, parameter_overrides=overrides(start_delay_s=60.0))
        try:
            for f in fields(TerrainNodeSettings):
                assert node.describe_parameter(f.name).description == help_text(f), f.name
            result, = node.set_parameters([Parameter('min_subscribers', value=101)])
            assert not result.successful and 'min_subscribers' in result.reason
            result, = node.set_parameters([Parameter('mode', value='warp')])
            assert not result.successful and 'mode' in result.reason
            assert node.exit_when_done is False
            result, = node.set_parameters([Parameter('exit_when_done', value=True)])
            assert result.successful and node.exit_when_done is True
        finally:
            node.destroy_node()
