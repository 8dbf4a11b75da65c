"""Terrain node: publishes the road input under the seven road wheels, one JointState per sample.

Topics (afv_interfaces.names): WHEEL_INPUTS (sensor_msgs/JointState, SIMULATION_CHAIN QoS):
name wheel_1..wheel_7, position = road displacement a_i (m), velocity = da_i/dt (m/s), stamp =
the sample's time t0 + k / sample_rate_hz, frame base_link. TERRAIN_STATUS (DiagnosticArray):
'started' (profile, speed, lag_wheel_i, ``samples`` = the run's sample count or 'endless',
``mode``; stamped t0) and 'done' (samples, duration, profile, speed). The dynamics node
reports a run that ends short of the announced ``samples`` as incomplete, and measures its
lag against the wall clock only when ``mode`` is realtime. CLOCK in 'fast' mode only.

Clocks: the start and pacing timers run on the steady clock (never on the ROS clock, which
may be simulation time); realtime stamps come from the node clock's now().

Pacing (which sample when, catch-up after a stall, the end of a run) is
:class:`afv_terrain.pacing.Pacer`; this node declares the parameters, calls the pacer from a
periodic steady-clock timer of the pacer's tick period, and turns its answers into messages.
Modes. 'realtime': each sample is published at the first tick at or after its due time (the
start + k / rate), ``realtime_batch`` samples per tick: the default 1 sends every sample as
soon as it is due (lowest latency, one callback per sample); a larger batch costs less CPU and
makes a sample wait up to batch / rate. Stamps start at the node clock's now(), and samples go
out when that clock reaches their stamps (small steps and slews of the system clock are
followed, see afv_terrain.pacing; with use_sim_time, steady time). After a stall
the overdue samples go out at the next ticks, in order with their own stamps, at most
``Pacer.max_burst`` per tick. 'fast': fast_batch samples every fast_period_s (steady clock),
never more than the flow control allows; stamps start at 0 and /clock follows the last
published stamp, so a graph on use_sim_time runs on simulation time. Flow control: in one
process the composed graph's ``flow_control`` callable; across processes the consumers'
acknowledgements on WHEEL_INPUTS_ACKNOWLEDGED (afv_interfaces.flow,
afv_terrain.pacing.Acknowledgements): at most ``flow_window`` samples beyond the slowest
acknowledging consumer, a new ack ticks at once, and ``min_subscribers`` in fast mode also
counts announced consumers. Without either (no consumer acknowledges) the throttle alone
(fast_batch / fast_period_s samples/s) sets the pace, and a slower subscriber's KEEP_LAST
queue may overflow: a subscriber that never acknowledges (ros2 topic echo) is never waited
for. A consumer whose ack publisher leaves the graph is dropped (CONSUMER_CHECK_PERIOD_S).
The status (TERRAIN_STATUS) is latched: a late joiner gets the current run's.

Parameter changes: changing any stream parameter (profile, speed, amplitude, ..., mode,
wheel_positions_m) while running restarts the stream at once with a new 'started' status; time keeps
going forward (the new run starts one sample after the last one, whatever the node clock
says), so stamps and /clock never go back. Throttle parameters (realtime_batch, fast_batch,
fast_period_s) apply at the next tick, where the timer takes the new period. A rejected change
(range, unknown profile, unreadable CSV, ...) leaves the run untouched.
"""
from __future__ import annotations

import sys
from collections.abc import Callable
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState
from std_msgs.msg import Header

from afv_interfaces import names
from afv_interfaces.messages import (
    diagnostic_array,
    diagnostic_status,
    ns_to_stamp,
    stamp_to_ns,
    wheel_input_message,
)
from afv_interfaces.qos import qos_for
from afv_interfaces.ros_parameters import check_update, current, declare
from afv_terrain.node_settings import THROTTLE_PARAMETERS, TerrainNodeSettings
from afv_terrain.pacing import (
    Acknowledgements,
    ClockFollower,
    Pacer,
    Throttle,
    Tick,
    stamp_origin_ns,
    tick_period_s,
)
from afv_terrain.run import TerrainRun, TerrainSettings, plan_run

STREAM_PARAMETERS = TerrainSettings.field_names() + ('mode',)
#: main(): after the run, spin until its samples are acknowledged, at most this long.
LINGER_S = 5.0
#: Samples computed per sampler call: a numpy call costs ~30 us whatever its length, which a
#: tick of one sample should not pay on its way to publish.
SAMPLE_CHUNK = 100


#: Steady period of the check for consumers that left the graph (fast-mode flow control).
CONSUMER_CHECK_PERIOD_S = 0.5


class TerrainNode(Node):
    """Streams a TerrainRun (core: afv_terrain.run) as JointState messages."""

    executable = 'terrain_node'

    def __init__(self, *, flow_control: Callable[[], int] | None = None,
                 start_when: Callable[[], bool] | None = None, acknowledged: bool = True,
                 **kwargs: Any) -> None:
        """``flow_control`` and ``start_when``: see the attributes of the same names.
        ``acknowledged``: listen to the consumers' acknowledgements (False: the composed
        graph, whose in-process flow control needs none; no ack then reaches its executor).
        """
        super().__init__(names.NODE_TERRAIN, **kwargs)
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        try:
            # Names, defaults, units and ranges from the specs: the node's own
            # (afv_terrain.node_settings) and the run's (the CLI's run options).
            self._settings = declare(self, TerrainNodeSettings)
            self._mode = self._settings.mode
            self._run = plan_run(declare(self, TerrainSettings))
        except ValueError as exc:
            self.get_logger().error(f'bad terrain configuration: {exc}')
            raise
        self._pending: TerrainRun | None = None
        self.add_on_set_parameters_callback(self._validate)
        self.add_post_set_parameters_callback(self._apply)

        self._wheel_publisher = self.create_publisher(JointState, names.WHEEL_INPUTS,
                                                      qos_for(names.WHEEL_INPUTS))
        self._status_publisher = self.create_publisher(DiagnosticArray, names.TERRAIN_STATUS,
                                                       qos_for(names.TERRAIN_STATUS))
        #: Fast-mode flow control across processes: the consumers' acknowledged progress.
        self.acknowledgements = Acknowledgements()
        self._ack_publishers_seen: set[str] = set()
        if acknowledged:
            self.create_subscription(Header, names.WHEEL_INPUTS_ACKNOWLEDGED, self._on_ack,
                                     qos_for(names.WHEEL_INPUTS_ACKNOWLEDGED))
        self._consumer_timer = None     # made with the first consumer (steady clock)
        self._clock_publisher = None
        self._advertise_clock()
        self._timer = None
        self._retime = False            # a throttle change: new timer period at the next tick
        self._pacer: Pacer | None = None    # the current run's schedule (None before the start)
        self._follower: ClockFollower | None = None     # realtime on the system clock
        self._last_stamp_ns: int | None = None
        self._names = names.wheel_names(self._run.sampler.wheel_count)
        self._message: JointState | None = None     # filled and published for every sample
        self._chunk: tuple[int, list, list] = (0, [], [])   # first index, displacement, velocity
        #: In-process flow control (composed graph): a callable giving how many more samples
        #: the consumers can take now; fast mode never publishes more than that per tick.
        self.flow_control = flow_control
        #: In-process start gate (composed graph): a callable; the stream starts at the first
        #: start tick where it returns true (and ``min_subscribers`` match). None: no gate.
        self.start_when = start_when
        self._start_timer = self.create_timer(self._settings.start_delay_s,
                                              self._on_start, clock=self._steady)

    # --- public state -------------------------------------------------------------------
    @property
    def done(self) -> bool:
        """True once the current run has published all its samples (never for endless runs)."""
        return self._pacer is not None and self._pacer.done

    @property
    def run(self) -> TerrainRun:
        return self._run

    @property
    def samples_published(self) -> int:
        """Samples of the current run published so far."""
        return 0 if self._pacer is None else self._pacer.published

    @property
    def pacer(self) -> Pacer | None:
        """The current run's schedule (None before the stream starts)."""
        return self._pacer

    @property
    def exit_when_done(self) -> bool:
        return self._settings.exit_when_done

    # --- parameters ---------------------------------------------------------------------
    def _run_settings(self, changes: dict) -> TerrainSettings:
        """The run's settings with ``changes`` (a parameter set) applied."""
        names = TerrainSettings.field_names()
        return self._run.settings.replace(**{k: v for k, v in changes.items() if k in names})

    def _throttle(self) -> Throttle:
        return self._settings.throttle()

    def _validate(self, parameters: list[Parameter]) -> SetParametersResult:
        checked = check_update(self, TerrainNodeSettings, parameters)
        if not checked.successful:
            self.get_logger().warning(f'rejected parameter update: {checked.reason}')
            return checked
        changes = {p.name: p.value for p in parameters if p.name in STREAM_PARAMETERS}
        if not changes:
            return SetParametersResult(successful=True)
        try:
            self._pending = plan_run(self._run_settings(changes))
        except ValueError as exc:
            self.get_logger().warning(f'rejected parameter update: {exc}')
            return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    def _apply(self, parameters: list[Parameter]) -> None:
        names = {p.name for p in parameters}
        self._settings = current(self, TerrainNodeSettings)
        if names & set(STREAM_PARAMETERS) and self._pending is not None:
            self._mode = self._settings.mode
            self._advertise_clock()
            self._run, self._pending = self._pending, None
            if self._pacer is not None:
                self.get_logger().info('stream parameters changed: restarting the stream')
                self._start_stream()
        elif names & set(THROTTLE_PARAMETERS) and self._pacer is not None:
            self._pacer.retune(self._throttle())
            self._retime = not self._pacer.done

    # --- streaming ----------------------------------------------------------------------
    def _on_start(self) -> None:
        wanted = self._settings.min_subscribers
        if self._wheel_publisher.get_subscription_count() < wanted or (
                self.start_when is not None and not self.start_when()):
            return      # the start timer fires again; stream once the graph is there
        if self._paced_by_acks() and len(self.acknowledgements.consumers) < wanted:
            return      # fast mode: wait until that many consumers have announced themselves
        self._start_timer.cancel()
        self.destroy_timer(self._start_timer)
        self._start_stream()

    def _advertise_clock(self) -> None:
        """Fast mode: the /clock publisher, from the moment the mode is fast (not from the
        first sample), so that a recorder discovers and records it from the run's start.
        """
        if self._mode == 'fast' and self._clock_publisher is None:
            self._clock_publisher = self.create_publisher(ClockMsg, names.CLOCK,
                                                          qos_for(names.CLOCK))

    def _start_stream(self) -> None:
        run = self._run
        self._advertise_clock()
        self._names = names.wheel_names(run.sampler.wheel_count)
        zeros = [0.0] * len(self._names)
        self._message = wheel_input_message(0, self._names, zeros, zeros)
        self._chunk = (0, [], [])
        values = {**run.start_values(), 'mode': self._mode}
        self.get_logger().info(f'streaming {run.profile.name} at {run.settings.speed_kmh:g} km/h, '
                               f'{values["samples"]} samples, {self._mode} mode')
        # The run starts when the timer's grid does (making a timer takes ~0.2 ms here), so
        # that its ticks fall just after the pacer's wake times; the stamp origin is the node
        # clock at that instant. The log line above (slow: ms) comes before; the status after,
        # before the first sample.
        throttle = self._throttle()
        self._make_timer(tick_period_s(self._mode, run.sample_rate, throttle))
        steady_ns, clock_ns = self._steady.now().nanoseconds, self.get_clock().now().nanoseconds
        start_ns = steady_ns + self._timer.time_until_next_call() - self._timer.timer_period_ns
        origin = stamp_origin_ns(self._mode, run.sample_rate, self._last_stamp_ns,
                                 clock_ns - (steady_ns - start_ns))
        self._pacer = Pacer(self._mode, run.sample_rate, run.sample_count, throttle,
                            start_ns=start_ns, stamp_origin_ns=origin)
        self.acknowledgements.run_started(origin)
        if self._paced_by_acks() and self.acknowledgements.waited:
            self.get_logger().info('fast mode paced by the acknowledgements of '
                                   f'{", ".join(self.acknowledgements.waited)}')
        # Real time on the system clock: samples go out when that clock reaches their stamps.
        follow = self._mode == 'realtime' and not self.get_clock().ros_time_is_active
        self._follower = ClockFollower(steady_ns, clock_ns) if follow else None
        self._status_publisher.publish(self._status(origin, names.RUN_STARTED, values))
        self._on_tick()     # sample 0 (and whatever fell due meanwhile) now

    def _make_timer(self, period_s: float) -> None:
        self._drop_timer()
        self._retime = False
        self._timer = self.create_timer(period_s, self._on_tick, clock=self._steady)

    def _drop_timer(self) -> None:
        if self._timer is not None:
            self._timer.cancel()
            self.destroy_timer(self._timer)
            self._timer = None

    # --- flow control across processes (fast mode) ---------------------------------------
    def _paced_by_acks(self) -> bool:
        """Fast mode without an in-process flow control: the consumers' acks pace the run."""
        return self._mode == 'fast' and self.flow_control is None

    def _on_ack(self, msg: Header) -> None:
        consumer = msg.frame_id
        if not consumer:
            return
        if consumer not in self.acknowledgements.stamps:
            self.get_logger().info(f'consumer {consumer} acknowledges the wheel inputs')
            if self._consumer_timer is None:
                self._consumer_timer = self.create_timer(
                    CONSUMER_CHECK_PERIOD_S, self._check_consumers, clock=self._steady)
        self.acknowledgements.record(consumer, stamp_to_ns(msg.stamp))
        pacer = self._pacer
        if pacer is not None and pacer.mode == 'fast' and self._paced_by_acks() and \
                not pacer.done:
            self._on_tick()     # new credit: publish now, not at the next timer tick

    def _check_consumers(self) -> None:
        """Drop a consumer whose acknowledgement publisher has left the graph (it died or
        ended): a dead consumer must not hold the run forever.
        """
        if not self.acknowledgements.stamps:
            return
        present = {names.absolute(info.node_name, info.node_namespace) for info in
                   self.get_publishers_info_by_topic(
                       self.resolve_topic_name(names.WHEEL_INPUTS_ACKNOWLEDGED))}
        self._ack_publishers_seen |= present
        for consumer in self.acknowledgements.consumers:
            if consumer in self._ack_publishers_seen and consumer not in present:
                self.acknowledgements.drop(consumer)
                self._ack_publishers_seen.discard(consumer)
                self.get_logger().warning(f'consumer {consumer} left the graph: no longer '
                                          'waiting for its acknowledgements')
                if self._pacer is not None and not self._pacer.done and \
                        self._pacer.mode == 'fast':
                    self._on_tick()

    def _credit(self) -> int | None:
        if self._pacer.mode != 'fast':
            return None
        if self.flow_control is not None:
            return int(self.flow_control())
        return self.acknowledgements.credit(self._pacer, self._settings.flow_window)

    def _on_tick(self) -> None:
        credit = self._credit()
        now_ns = self._steady.now().nanoseconds
        if self._follower is not None:
            now_ns = self._follower.reading(now_ns, self.get_clock().now().nanoseconds)
        tick = self._pacer.tick(now_ns, credit)
        if tick.count:
            self._publish(tick)
        if tick.wake_ns is None:
            self._finish()
        elif self._retime:
            self._make_timer(self._pacer.tick_period_s)

    def _inputs(self, tick: Tick) -> tuple[list, list]:
        """Displacement and velocity rows of the tick's samples, from the chunk computed ahead."""
        first, rows_d, rows_v = self._chunk
        if not first <= tick.first <= tick.first + tick.count <= first + len(rows_d):
            first = tick.first
            count = int(min(max(tick.count, SAMPLE_CHUNK), tick.count + self._pacer.remaining))
            inputs = self._run.sampler.sample_indices(first, count, self._run.sample_rate)
            rows_d, rows_v = inputs.displacement.tolist(), inputs.velocity.tolist()
            self._chunk = (first, rows_d, rows_v)
        start = tick.first - first
        return rows_d[start:start + tick.count], rows_v[start:start + tick.count]

    def _publish(self, tick: Tick) -> None:
        displacement, velocity = self._inputs(tick)
        # One message reused: publish() serialises at once, and a fresh JointState per sample
        # costs more than filling one.
        message = self._message
        for offset, index in enumerate(tick.indices):
            stamp_ns = self._pacer.stamp_ns(index)
            message.header.stamp = ns_to_stamp(stamp_ns)
            message.position = displacement[offset]
            message.velocity = velocity[offset]
            self._wheel_publisher.publish(message)
        self._last_stamp_ns = stamp_ns
        if self._pacer.mode == 'fast':
            self._clock_publisher.publish(ClockMsg(clock=ns_to_stamp(stamp_ns)))

    def _status(self, stamp_ns: int, message: str, values: dict) -> DiagnosticArray:
        """A DiagnosticArray with one OK status of this node (name: the node name;
        hardware_id: its fully qualified name, as every node of the graph says).
        """
        return diagnostic_array(stamp_ns, [diagnostic_status(
            self.get_name(), self.get_fully_qualified_name(), DiagnosticStatus.OK, message,
            values)],
            frame_id=names.FRAME_CHASSIS)

    def _finish(self) -> None:
        self._drop_timer()
        published = self._pacer.published
        final_ns = (self._pacer.stamp_ns(published - 1) if published
                    else self._pacer.stamp_origin_ns)
        self._status_publisher.publish(
            self._status(final_ns, names.RUN_DONE, self._run.done_values(published)))
        self.get_logger().info(f'run complete: {published} samples')


def main(args: list[str] | None = None) -> int:
    from afv_interfaces.runner import events_executor, run_node
    return run_node(TerrainNode, args, executor=events_executor,
                    until=lambda node: node.done and node.exit_when_done, linger_s=LINGER_S)


if __name__ == '__main__':
    sys.exit(main())
