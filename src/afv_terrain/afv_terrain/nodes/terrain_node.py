"""Terrain node: publishes the road input under the seven road wheels, one JointState per sample.

Topics (afv_dynamics.topics): WHEEL_INPUTS (sensor_msgs/JointState, SIMULATION_CHAIN QoS):
name wheel_1..wheel_7, position = road displacement a_i (m), velocity = da_i/dt (m/s), stamp =
the sample's time t0 + k / sample_rate_hz, frame base_link. TERRAIN_STATUS (DiagnosticArray):
'started' (profile, speed, lag_wheel_i) and 'done' (samples, duration, profile, speed).
CLOCK in 'fast' mode only.

Modes. 'realtime': a steady-clock timer publishes the samples that are due (realtime_batch per
tick); stamps start at the node clock's now(). 'fast': fast_batch samples every fast_period_s
(steady clock), stamps start at 0 and /clock follows the last published stamp, so a graph on
use_sim_time runs on simulation time. The single-threaded executor takes one message per
subscription per wait, so the throttle (fast_batch / fast_period_s samples/s) must stay below
what the subscribers can take, or their KEEP_LAST queues overflow.

Parameter changes: changing any stream parameter (profile, speed, amplitude, ..., mode,
model_preset) while running restarts the stream at once with a new 'started' status; time keeps
going forward (the new run starts one sample after the last one), so /clock never goes back.
Throttle parameters (realtime_batch, fast_batch, fast_period_s) apply at the next tick. A
rejected change (range, unknown profile, unreadable CSV, ...) leaves the run untouched.
"""
from __future__ import annotations

import math
import sys

from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState

from afv_dynamics import topics

from afv_terrain.profiles import PROFILE_NAMES
from afv_terrain.profiles.iso8608 import ROAD_CLASSES
from afv_terrain.run import TerrainRun, TerrainSettings, plan_run
from afv_terrain.nodes.messages import stamp, status_message, wheel_input_message, wheel_names

MODES = ('realtime', 'fast')
STREAM_PARAMETERS = TerrainSettings.field_names() + ('mode',)
THROTTLE_PARAMETERS = ('realtime_batch', 'fast_batch', 'fast_period_s')
REALTIME_CATCH_UP = 10      # at most this many ticks' worth of samples per tick after a stall
LINGER_S = 0.5              # main(): keep spinning after the run so reliable messages get out


def _floats(low: float, high: float) -> dict:
    return {'floating_point_range': [FloatingPointRange(from_value=low, to_value=high, step=0.0)]}


def _integers(low: int, high: int) -> dict:
    return {'integer_range': [IntegerRange(from_value=low, to_value=high, step=1)]}


# name, default, description, range/constraints
_PARAMETERS = (
    ('profile', 'paper-track', 'Road profile', {'additional_constraints': ', '.join(PROFILE_NAMES)}),
    ('speed_kmh', 40.0, 'Vehicle speed V (km/h), > 0', _floats(0.0, 150.0)),
    ('amplitude', 0.15, "Amplitude (m): paper-track swings 0..A' (1 - cos), sinusoid +/-A; "
     'bump height', _floats(0.0, 2.0)),
    ('wavelength', 4.0, 'Wavelength lambda (m); bump length', _floats(0.01, 1000.0)),
    ('iso_class', 'C', 'ISO 8608 road class', {'additional_constraints': ' '.join(ROAD_CLASSES)}),
    ('seed', 0, 'ISO 8608 random-phase seed (same seed, same road)', _integers(0, 2**31 - 1)),
    ('road_length', 1000.0, 'ISO 8608 road length (m); periodic beyond', _floats(1.0, 1.0e5)),
    ('csv_path', '', 'CSV profile file: distance (m), elevation (m), optional header', {}),
    ('sample_rate_hz', 1000.0, 'Samples per second of simulation time (Hz)', _floats(1.0, 1.0e4)),
    ('duration_s', 6.0, 'Run length (s); 0 = whole pass of a bounded profile, endless otherwise',
     _floats(0.0, 86400.0)),
    ('mode', 'realtime', "'realtime' (steady timer) or 'fast' (throttled, publishes /clock)",
     {'additional_constraints': ' '.join(MODES)}),
    ('model_preset', 'plausible', 'afv_dynamics preset or YAML path (wheel positions)', {}),
    ('start_delay_s', 0.5, 'Steady-clock wait before the first sample, so subscribers match',
     _floats(0.0, 60.0)),
    ('realtime_batch', 10, 'Realtime: samples per tick (tick = batch / rate)', _integers(1, 1000)),
    ('fast_batch', 50, 'Fast: samples per tick', _integers(1, 10000)),
    ('fast_period_s', 0.02, 'Fast: tick period (steady s); rate = fast_batch / fast_period_s',
     _floats(0.0, 1.0)),
    ('exit_when_done', False, 'main() returns when the run is complete', {}),
    ('min_subscribers', 0, 'Start streaming only once this many subscriptions match the wheel '
     'inputs (after start_delay_s), so no process of the graph misses the first samples',
     _integers(0, 100)),
)


class TerrainNode(Node):
    """Streams a TerrainRun (core: afv_terrain.run) as JointState messages."""

    executable = 'terrain_node'

    def __init__(self, **kwargs) -> None:
        super().__init__('terrain_node', **kwargs)
        for name, default, description, constraints in _PARAMETERS:
            self.declare_parameter(name, default,
                                   ParameterDescriptor(description=description, **constraints))
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        try:
            self._mode = self._checked_mode(self.get_parameter('mode').value)
            self._run = plan_run(self._settings({}))
        except ValueError as exc:
            self.get_logger().error(f'bad terrain configuration: {exc}')
            raise
        self._pending: TerrainRun | None = None
        self.add_on_set_parameters_callback(self._validate)
        self.add_post_set_parameters_callback(self._apply)

        self._wheel_publisher = self.create_publisher(JointState, topics.WHEEL_INPUTS,
                                                      topics.SIMULATION_CHAIN)
        self._status_publisher = self.create_publisher(DiagnosticArray, topics.TERRAIN_STATUS,
                                                       topics.STATUS)
        self._clock_publisher = None
        self._timer = None
        self._streaming = False
        self._done = False
        self._next = 0                  # index of the next sample of the current run
        self._t0_ns = 0                 # stamp of sample 0 of the current run
        self._last_stamp_ns: int | None = None
        self._steady_start_ns = 0       # steady time of sample 0 (realtime pacing)
        self._names = wheel_names(self._run.sampler.wheel_count)
        #: In-process flow control (composed graph): a callable giving how many more samples
        #: the consumers can take now; fast mode never publishes more than that per tick.
        self.flow_control = None
        self._start_timer = self.create_timer(self.get_parameter('start_delay_s').value,
                                              self._on_start, clock=self._steady)

    # --- public state -------------------------------------------------------------------
    @property
    def done(self) -> bool:
        """True once the current run has published all its samples (never for endless runs)."""
        return self._done

    @property
    def run(self) -> TerrainRun:
        return self._run

    @property
    def samples_published(self) -> int:
        """Samples of the current run published so far."""
        return self._next

    @property
    def exit_when_done(self) -> bool:
        return bool(self.get_parameter('exit_when_done').value)

    # --- parameters ---------------------------------------------------------------------
    def _settings(self, changes: dict) -> TerrainSettings:
        values = {name: changes.get(name, self.get_parameter(name).value)
                  for name in TerrainSettings.field_names()}
        return TerrainSettings(**values)

    @staticmethod
    def _checked_mode(mode: str) -> str:
        if mode not in MODES:
            raise ValueError(f'mode: expected one of {", ".join(MODES)}, got {mode!r}')
        return mode

    def _validate(self, parameters: list[Parameter]) -> SetParametersResult:
        changes = {p.name: p.value for p in parameters if p.name in STREAM_PARAMETERS}
        if not changes:
            return SetParametersResult(successful=True)
        try:
            if 'mode' in changes:
                self._checked_mode(changes['mode'])
            self._pending = plan_run(self._settings(changes))
        except ValueError as exc:
            self.get_logger().warning(f'rejected parameter update: {exc}')
            return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    def _apply(self, parameters: list[Parameter]) -> None:
        names = {p.name for p in parameters}
        if names & set(STREAM_PARAMETERS) and self._pending is not None:
            self._mode = self.get_parameter('mode').value
            self._run, self._pending = self._pending, None
            if self._streaming or self._done:
                self.get_logger().info('stream parameters changed: restarting the stream')
                self._start_stream()
        elif names & set(THROTTLE_PARAMETERS) and self._streaming:
            self._make_timer()

    # --- streaming ----------------------------------------------------------------------
    def _on_start(self) -> None:
        wanted = self.get_parameter('min_subscribers').value
        if self._wheel_publisher.get_subscription_count() < wanted:
            return      # the start timer fires again; stream once the graph is there
        self._start_timer.cancel()
        self.destroy_timer(self._start_timer)
        self._start_stream()

    def _start_stream(self) -> None:
        run = self._run
        if self._last_stamp_ns is not None and self._mode == 'fast':
            self._t0_ns = self._last_stamp_ns + round(1e9 / run.sample_rate)
        elif self._mode == 'fast':
            self._t0_ns = 0
        else:
            self._t0_ns = self.get_clock().now().nanoseconds
        if self._mode == 'fast' and self._clock_publisher is None:
            self._clock_publisher = self.create_publisher(ClockMsg, topics.CLOCK, topics.CLOCK_QOS)
        self._next = 0
        self._done = False
        self._streaming = True
        self._steady_start_ns = self._steady.now().nanoseconds
        self._names = wheel_names(run.sampler.wheel_count)
        values = {**run.start_values(), 'mode': self._mode}
        self._status_publisher.publish(status_message(self._t0_ns, 'started', values))
        self.get_logger().info(f'streaming {run.profile.name} at {run.settings.speed_kmh:g} km/h, '
                               f'{values["samples"]} samples, {self._mode} mode')
        self._make_timer()

    def _make_timer(self) -> None:
        if self._timer is not None:
            self._timer.cancel()
            self.destroy_timer(self._timer)
        if self._mode == 'fast':
            period = self.get_parameter('fast_period_s').value
        else:
            period = self.get_parameter('realtime_batch').value / self._run.sample_rate
        self._timer = self.create_timer(period, self._on_tick, clock=self._steady)

    def _remaining(self) -> float:
        count = self._run.sample_count
        return math.inf if count is None else count - self._next

    def _on_tick(self) -> None:
        if self._mode == 'fast':
            count = min(self.get_parameter('fast_batch').value, self._remaining())
            if self.flow_control is not None:
                count = min(count, max(0, int(self.flow_control())))
        else:
            elapsed_ns = self._steady.now().nanoseconds - self._steady_start_ns
            due = int(elapsed_ns * self._run.sample_rate // 1e9) + 1   # samples with t <= elapsed
            limit = REALTIME_CATCH_UP * self.get_parameter('realtime_batch').value
            count = min(due - self._next, limit, self._remaining())
        if count > 0:
            self._publish(int(count))
        if self._remaining() <= 0:
            self._finish()

    def _stamp_ns(self, index: int) -> int:
        return self._t0_ns + round(index * 1e9 / self._run.sample_rate)

    def _publish(self, count: int) -> None:
        inputs = self._run.sampler.sample_indices(self._next, count, self._run.sample_rate)
        displacement, velocity = inputs.displacement.tolist(), inputs.velocity.tolist()
        # One message reused for the batch: publish() serialises at once, and a fresh
        # JointState per sample costs more than filling one.
        message = wheel_input_message(0, self._names, displacement[0], velocity[0])
        for offset in range(count):
            stamp_ns = self._stamp_ns(self._next + offset)
            message.header.stamp = stamp(stamp_ns)
            message.position = displacement[offset]
            message.velocity = velocity[offset]
            self._wheel_publisher.publish(message)
        self._next += count
        self._last_stamp_ns = stamp_ns
        if self._mode == 'fast':
            self._clock_publisher.publish(ClockMsg(clock=stamp(stamp_ns)))

    def _finish(self) -> None:
        self._timer.cancel()
        self.destroy_timer(self._timer)
        self._timer = None
        self._streaming = False
        self._done = True
        final_ns = self._last_stamp_ns if self._last_stamp_ns is not None else self._t0_ns
        self._status_publisher.publish(
            status_message(final_ns, 'done', self._run.done_values(self._next)))
        self.get_logger().info(f'run complete: {self._next} samples')


def main(args: list[str] | None = None) -> int:
    from afv_dynamics.nodes.runner import run_node
    return run_node(TerrainNode, args, until=lambda node: node.done and node.exit_when_done,
                    linger_s=LINGER_S)


if __name__ == '__main__':
    sys.exit(main())
