"""Node ``dynamics`` (executable dynamics_node): steps the 28-state vehicle-occupant model on
the terrain's wheel inputs. Topic and service names are relative (afv_interfaces.names):
below as they resolve in the default namespace.

Subscribes  /terrain/wheel_inputs   sensor_msgs/JointState (wheel_1..7: position = road
                                    displacement m, velocity = road velocity m/s)
            /seat_optimiser/result  std_msgs/String JSON (latched; used when
                                    ``use_optimiser_result`` is true)
            /terrain/status         diagnostic_msgs/DiagnosticArray ('started' = new run)
Publishes   /dynamics/seat/imu      sensor_msgs/Imu, seat vertical acceleration, every sample
            /dynamics/head/imu      sensor_msgs/Imu, head vertical acceleration, every sample
            /dynamics/body_accelerations  sensor_msgs/JointState, head, torsos, thigh/pelvis,
                                    chassis bounce and pitch; *effort* = acceleration
                                    (m/s², rad/s²), position/velocity = displacement/velocity
            /dynamics/state         sensor_msgs/JointState, all 14 dof (same field use)
            /dynamics/comfort       diagnostic_msgs/DiagnosticArray, ISO 2631-1 Wk figures
                                    (``complete``, ``samples_seen``, ``samples_announced``)
            /diagnostics            diagnostic_msgs/DiagnosticArray, input-stream counters
                                    (gaps, ..., completeness) and the real-time lag
Service     /dynamics/reset         std_srvs/Trigger: end the run; pending parameters apply
            /terrain/wheel_inputs/acknowledged  std_msgs/Header: the last wheel input
                                    stepped (fast-mode flow control, afv_interfaces.flow)

``exit_when_done``: the run ends once every sample up to the terrain's 'done' is stepped (or
the input went idle after it); the node publishes the final status and main() returns.

Each sample advances the model exactly from the previous input stamp to its own, so
outputs depend only on the input sequence. A run ends on a reset call, when the input
has been idle for ``idle_reset_s``, or when /terrain/status says 'started' (the new run
begins at that status's stamp). Model parameters (preset, input mode, seat Kp/Cp/Xp)
are validated when set and take effect at the next run.

Completeness: the terrain's 'started' status announces the run's sample count; a run that
ends before it has seen that many samples is reported as incomplete (WARN on /diagnostics,
``complete: false`` on its comfort figures, message 'incomplete' instead of 'final').

Real-time lag: when the 'started' status says ``mode: realtime`` the stamps are wall-clock
times, and each output's lag (system clock at publication minus its stamp,
:mod:`afv_dynamics.lag`) is reported on /diagnostics, WARN past ``max_lag_s``. In fast mode
(simulation-time stamps) or without a 'started' status the lag is 'not applicable'.

Housekeeping (the idle timer) runs on the steady clock, never on the ROS clock: with
``use_sim_time`` and no /clock it would never fire.
"""
from __future__ import annotations

import json
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Header, String
from std_srvs.srv import Trigger

from afv_dynamics.lag import LagMonitor, LagSummary
from afv_dynamics.model import DOF_NAMES, build_model, load_preset
from afv_dynamics.model.params import ParameterFileError
from afv_dynamics.nodes.messages import WheelInputError, wheel_inputs_from_joint_state
from afv_dynamics.settings import DynamicsNodeSettings, ModelSettings
from afv_dynamics.stream import RideStream, RunCompleteness, StampError
from afv_interfaces import names
from afv_interfaces.flow import ACK_PERIOD_S, Acknowledger
from afv_interfaces.messages import (
    diagnostic_array,
    diagnostic_status,
    diagnostic_values,
    joint_state,
    ns_to_stamp,
    stamp_to_ns,
    vertical_imu,
)
from afv_interfaces.qos import qos_for
from afv_interfaces.ros_parameters import (
    current,
    declare,
    settings_from_values,
    unset_refusal,
)
from afv_interfaces.runner import events_executor, run_node
from afv_interfaces.specs import fields

BODIES = ('head', 'upper_torso', 'lower_torso', 'thigh_pelvis', 'chassis_bounce', 'chassis_pitch')
MODEL_PARAMETERS = tuple(f.name for f in fields(ModelSettings))
RESET_SERVICE = names.DYNAMICS_RESET
IDLE_CHECK_PERIOD_S = 0.5
LAG_STATUS = 'dynamics: real-time lag'
STREAM_STATUS = 'dynamics: input stream'
NO_ANNOUNCEMENT = "no terrain 'started' status said the stamps are wall-clock times"


def _announced_samples(text: str | None) -> int | None:
    """The 'samples' value of a terrain 'started' status ('endless' or missing: None)."""
    try:
        count = int(text)
    except (TypeError, ValueError):
        return None
    return count if count >= 0 else None


def lag_reason(mode: str | None) -> str | None:
    """Why a run announced in ``mode`` has no wall-clock lag (None: it has one)."""
    if mode == 'realtime':
        return None
    if mode is None:
        return NO_ANNOUNCEMENT
    return f'{mode} mode: the stamps are simulation time, not wall-clock times'


class DynamicsNode(Node):
    """Thin ROS wrapper around :class:`afv_dynamics.stream.RideStream`."""

    executable = 'dynamics_node'

    def __init__(self, **kwargs) -> None:
        super().__init__(names.NODE_DYNAMICS, **kwargs)
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_post_set_parameters_callback(self._after_parameters)
        self._declare_parameters()
        self._pending_model = False
        self._cache_hot_parameters()
        self.stream = RideStream(self._build_model(), gap_factor=self._settings.gap_factor)
        self.lag = LagMonitor(self._settings.max_lag_s)
        self.lag.reset(NO_ANNOUNCEMENT)
        self._lag_warned = False
        self._comfort_warned: str | None = None     # the disabled-comfort reason logged
        self._announced: tuple[int | None, str | None] | None = None
        self._last_input_wall = time.monotonic()
        self._samples_since_state = 0
        self._comfort_next_ns: int | None = None
        rows = self.stream.model.output_index
        self._seat_row, self._head_row = rows('seat.acceleration'), rows('head.acceleration')

        # Names and QoS from the graph's table (afv_interfaces.names, .qos).
        self._seat_msg = vertical_imu(0, names.FRAME_SEAT, 0.0)
        self._head_msg = vertical_imu(0, names.FRAME_HEAD, 0.0)
        self.seat_pub = self.create_publisher(Imu, names.SEAT_IMU, qos_for(names.SEAT_IMU))
        self.head_pub = self.create_publisher(Imu, names.HEAD_IMU, qos_for(names.HEAD_IMU))
        self.body_pub = self.create_publisher(JointState, names.BODY_ACCELERATIONS,
                                              qos_for(names.BODY_ACCELERATIONS))
        self.state_pub = self.create_publisher(JointState, names.STATE, qos_for(names.STATE))
        self.comfort_pub = self.create_publisher(DiagnosticArray, names.COMFORT,
                                                 qos_for(names.COMFORT))
        self.diag_pub = self.create_publisher(DiagnosticArray, names.DIAGNOSTICS,
                                              qos_for(names.DIAGNOSTICS))
        # Flow control across processes (afv_interfaces.flow): announce this consumer before
        # subscribing to the wheel inputs, so a terrain that sees the subscription has (or
        # soon gets: transient local) the announcement too.
        self._ack_pub = self.create_publisher(Header, names.WHEEL_INPUTS_ACKNOWLEDGED,
                                              qos_for(names.WHEEL_INPUTS_ACKNOWLEDGED))
        self._acker = Acknowledger()
        self._acknowledge(0, announce=True)
        #: The current run's end as the terrain said it ('done' stamp); set: exit_when_done
        #: ends the run once every sample up to it is stepped.
        self._done_stamp_ns: int | None = None
        self._started_ns: int | None = None     # stamp of the last 'started' status
        #: True once a run the terrain said done has ended (main() returns with
        #: exit_when_done).
        self.finished = False
        # The status subscription first: a terrain waiting for its wheel-input subscribers
        # then finds this one matched too (the status is latched for late joiners anyway).
        self.create_subscription(DiagnosticArray, names.TERRAIN_STATUS, self._on_terrain_status,
                                 qos_for(names.TERRAIN_STATUS))
        self.create_subscription(JointState, names.WHEEL_INPUTS, self._on_wheel_inputs,
                                 qos_for(names.WHEEL_INPUTS))
        self.create_subscription(String, names.SEAT_PARAMETERS, self._on_optimiser_result,
                                 qos_for(names.SEAT_PARAMETERS))
        #: A 'started' status for a run that begins later: (first stamp, samples, mode).
        self._next_run: tuple[int, int | None, str | None] | None = None
        self.create_service(Trigger, RESET_SERVICE, self._on_reset)
        # Steady clock: on the ROS clock (use_sim_time, no /clock) it would never fire.
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(IDLE_CHECK_PERIOD_S, self._check_idle, clock=self._steady)
        self.create_timer(ACK_PERIOD_S, self._on_ack_timer, clock=self._steady)

    # --- flow control and the end of a run --------------------------------------------------
    def _acknowledge(self, stamp_ns: int | None, announce: bool = False) -> None:
        # Only while a terrain listens (the announcement always: it is latched for one that
        # comes later); in the composed graph no ack is sent.
        if stamp_ns is not None and (announce or self._ack_pub.get_subscription_count()):
            self._ack_pub.publish(Header(stamp=ns_to_stamp(stamp_ns),
                                         frame_id=self.get_fully_qualified_name()))

    def _on_ack_timer(self) -> None:
        self._acknowledge(self._acker.due())

    @property
    def exit_when_done(self) -> bool:
        return self._settings.exit_when_done

    def _check_run_end(self) -> None:
        """exit_when_done: end the run once every sample up to the terrain's 'done' is in."""
        last = self.stream.last_stamp_ns
        if not self.exit_when_done or self._done_stamp_ns is None or last is None or \
                last < self._done_stamp_ns:
            return
        self.get_logger().info(f'the terrain is done and every sample up to {last} ns is '
                               'stepped: the run has ended')
        self._start_new_run()
        self._acknowledge(self._acker.due())
        self.finished = True

    # --- parameters ---------------------------------------------------------
    def _declare_parameters(self) -> None:
        # Generated from the settings specs (afv_dynamics.settings): names, defaults, units
        # and ranges are the ones the CLI's run options and RunSpec use.
        # The settings in force, typed: kept up to date by the post-set callback.
        self._model = declare(self, ModelSettings)
        self._settings = declare(self, DynamicsNodeSettings)

    def _model_settings(self, overrides: dict) -> ModelSettings:
        """The model settings with ``overrides`` (parameter values by name) applied."""
        # an unset seat parameter (None: the preset's value) is declared without a value
        return settings_from_values(ModelSettings, {
            **{f.name: getattr(self._model, f.name) for f in fields(ModelSettings)},
            **overrides})

    def _build_model(self):
        return build_model(self._model.params(), input_mode=self._model.input_mode)

    def _validate_parameters(self, params: list[Parameter]) -> SetParametersResult:
        refusal = unset_refusal(self, params)
        if refusal is not None:
            return refusal
        overrides = {p.name: p.value for p in params if p.name in MODEL_PARAMETERS}
        if not overrides:
            return SetParametersResult(successful=True)
        try:
            if not self.has_parameter(MODEL_PARAMETERS[-1]):   # still declaring: check alone
                if 'preset' in overrides:
                    load_preset(overrides['preset'])
                return SetParametersResult(successful=True)
            self._model_settings(overrides).params()
        except (ParameterFileError, ValueError) as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    def _after_parameters(self, params: list[Parameter]) -> None:
        if not hasattr(self, 'stream'):
            return      # still declaring; __init__ reads everything once declared
        self._model = current(self, ModelSettings)
        self._settings = current(self, DynamicsNodeSettings)
        if any(p.name in MODEL_PARAMETERS for p in params):
            self._pending_model = True
            self.get_logger().info('model parameters changed: they apply at the next run')
        self._cache_hot_parameters()

    def _cache_hot_parameters(self) -> None:
        """Settings read on every sample, as plain attributes (the hot path)."""
        self._state_divisor = self._settings.state_divisor
        self._comfort_period_ns = int(self._settings.comfort_period_s * 1e9)
        if hasattr(self, 'stream'):
            self.stream.gap_factor = self._settings.gap_factor
            self.lag.limit_s = self._settings.max_lag_s

    # --- runs ---------------------------------------------------------------
    def _start_new_run(self) -> None:
        self._publish_status(final=True)
        ended = self.stream.completeness()
        if ended.samples_seen and ended.complete is False:
            self.get_logger().warning(f'run ended incomplete: {ended.describe()}')
        model = None
        if self._pending_model:
            model = self._build_model()
            self._pending_model = False
            rows = model.output_index
            self._seat_row, self._head_row = rows('seat.acceleration'), rows('head.acceleration')
        self.stream.reset(model)
        self.lag.reset(NO_ANNOUNCEMENT)
        self._lag_warned = False
        self._announced = None
        self._comfort_next_ns = None
        self._next_run = None
        self._done_stamp_ns = None

    def announce_run(self, samples: int | None, mode: str | None) -> None:
        """The run now starting (or started at its status's stamp) has ``samples`` samples
        and its stamps are ``mode`` ('realtime': wall-clock times) -- what the terrain's
        'started' status says; the composed graph also calls it. Saying it twice is once.
        """
        if self._announced == (samples, mode):
            return
        self._announced = (samples, mode)
        self.stream.announce(samples)
        self.lag.reset(lag_reason(mode))
        self._lag_warned = False

    def completeness(self) -> RunCompleteness:
        """How much of the current run was seen, against the terrain's announced count."""
        return self.stream.completeness()

    def lag_summary(self) -> LagSummary:
        return self.lag.summary()

    def publish_final_status(self) -> None:
        """/diagnostics and /dynamics/comfort of the run as it ended (the composed graph's
        last word on a run; 'incomplete' when short of its announced count).
        """
        self._publish_status(final=True)

    def _on_reset(self, request, response):
        self._start_new_run()
        response.success = True
        response.message = 'run ended; the next wheel input starts a new run from rest'
        return response

    def _check_idle(self) -> None:
        idle = self._settings.idle_reset_s
        if idle > 0 and self.stream.running and time.monotonic() - self._last_input_wall > idle:
            self.get_logger().info(f'no input for {idle} s: the run has ended')
            said_done = self._done_stamp_ns is not None
            self._start_new_run()
            self.finished = self.finished or said_done

    def _on_terrain_status(self, msg: DiagnosticArray) -> None:
        """'started' stamped t0: samples from t0 on are a new run of the announced count;
        'done': the terrain has published the current run's last sample.
        """
        stamp_ns = stamp_to_ns(msg.header.stamp)
        for status in msg.status:
            if status.message == names.RUN_STARTED:
                self._started_ns = stamp_ns
                if self._done_stamp_ns is not None and stamp_ns > self._done_stamp_ns:
                    self._done_stamp_ns = None      # a new run: the old end is no end
                values = diagnostic_values(status)
                self._on_started(stamp_ns, _announced_samples(values.get('samples')),
                                 values.get('mode'))
            elif status.message == names.RUN_DONE:
                if (self._next_run is None or stamp_ns < self._next_run[0]) and \
                        self._started_ns is not None and stamp_ns >= self._started_ns:
                    # the current run's end (a latched 'done' of an earlier run is not)
                    self.stream.mark_done()
                    self._done_stamp_ns = stamp_ns
                    self._check_run_end()

    def _on_started(self, start_ns: int, samples: int | None, mode: str | None) -> None:
        first, last = self.stream.first_stamp_ns, self.stream.last_stamp_ns
        if last is None or first == start_ns:
            # Before the run's first sample, or its first samples came before the status.
            self.announce_run(samples, mode)
        elif last >= start_ns:
            self.get_logger().warning(
                f'terrain restarted at {start_ns} ns but samples up to {last} ns were already '
                'integrated into the previous run; starting a new run now')
            self._start_new_run()
            self.announce_run(samples, mode)
        else:
            self._next_run = (start_ns, samples, mode)
            self.get_logger().info(f'terrain started a new run at {start_ns} ns: the current '
                                   'run ends there')

    def _on_optimiser_result(self, msg: String) -> None:
        if not self._settings.use_optimiser_result:
            return
        try:
            result = json.loads(msg.data)
            if result.get('status', 'done') != 'done':
                # A failed or running optimisation carries no seat values.
                self.get_logger().info(
                    f"/seat_optimiser/result: status {result.get('status')!r}, no seat "
                    'values taken')
                return
            updates = [Parameter(name, value=float(result[k]))
                       for k, name in (('seat_stiffness', 'seat_stiffness_n_per_m'),
                                       ('seat_damping', 'seat_damping_n_s_per_m'))
                       if k in result]
        except (ValueError, TypeError) as exc:
            self.get_logger().warning(f'/seat_optimiser/result: not usable JSON ({exc})')
            return
        if updates:
            for outcome in self.set_parameters(updates):
                if not outcome.successful:
                    self.get_logger().warning(f'optimiser result rejected: {outcome.reason}')

    # --- the sample path ----------------------------------------------------
    def _on_wheel_inputs(self, msg: JointState) -> None:
        stamp_ns = stamp_to_ns(msg.header.stamp)
        self._step(msg, stamp_ns)
        # processed (stepped and published, or refused): acknowledged for flow control
        self._acknowledge(self._acker.processed(stamp_ns))
        if self._done_stamp_ns is not None:
            self._check_run_end()

    def _step(self, msg: JointState, stamp_ns: int) -> None:
        self._last_input_wall = time.monotonic()
        if self._next_run is not None and stamp_ns >= self._next_run[0]:
            _, samples, mode = self._next_run
            self._start_new_run()
            self.announce_run(samples, mode)
        try:
            u = wheel_inputs_from_joint_state(msg)
            step = self.stream.feed(stamp_ns, u)
        except (WheelInputError, StampError) as exc:
            if isinstance(exc, WheelInputError):
                self.stream.counters.rejected_messages += 1
            self.get_logger().warning(str(exc), throttle_duration_sec=1.0)
            self._publish_status(event=str(exc))
            return
        if step.gap_s is not None:
            message = (f'input gap of {step.gap_s:.6f} s at stamp {stamp_ns} ns '
                       f'(nominal {self.stream.nominal_period_s:.6f} s): integrated across it')
            self.get_logger().warning(message, throttle_duration_sec=1.0)
            self._publish_status(event=message)
        y = step.outputs
        # Reuse one message per topic: publish() serialises at once, and building a fresh
        # Imu (header, quaternion, vectors, covariances) costs more than the model step.
        stamp = ns_to_stamp(stamp_ns)
        for pub, msg, row in ((self.seat_pub, self._seat_msg, self._seat_row),
                              (self.head_pub, self._head_msg, self._head_row)):
            msg.header.stamp = stamp
            msg.linear_acceleration.z = float(y[row])
            pub.publish(msg)
        lag = self.lag.record(stamp_ns, time.time_ns())   # system clock, as realtime stamps
        if lag is not None and lag > self.lag.limit_s and not self._lag_warned and \
                self.lag.behind:
            self._lag_warned = True     # once per run; the periodic status keeps saying it
            message = self.lag.summary().describe()
            self.get_logger().warning(message)
            self._publish_status(event=message)
        self._samples_since_state += 1
        if self._samples_since_state >= self._state_divisor:
            self._samples_since_state = 0
            self._publish_state(stamp_ns, y)
        if self._comfort_next_ns is None:
            self._comfort_next_ns = stamp_ns + self._comfort_period_ns
        elif stamp_ns >= self._comfort_next_ns:
            self._comfort_next_ns += self._comfort_period_ns
            self._publish_status()

    def _publish_state(self, stamp_ns: int, y: np.ndarray) -> None:
        idx = self.stream.model.output_index

        def values(dofs, quantity):
            return [y[idx(f'{d}.{quantity}')] for d in dofs]

        for pub, dofs in ((self.body_pub, BODIES), (self.state_pub, DOF_NAMES)):
            pub.publish(joint_state(stamp_ns, names.FRAME_CHASSIS, dofs,
                                    values(dofs, 'displacement'), values(dofs, 'velocity'),
                                    values(dofs, 'acceleration')))

    def _publish_status(self, event: str | None = None, final: bool = False) -> None:
        """/diagnostics (input stream, real-time lag) and /dynamics/comfort of the run so far.

        ``final``: the run has ended; one short of its announced count is 'incomplete'
        (WARN, and its comfort figures say 'incomplete' and ``complete: false``).
        """
        stamp_ns = self.stream.last_stamp_ns   # 0 is a stamp (simulation time's first)
        if stamp_ns is None:
            stamp_ns = self.get_clock().now().nanoseconds
        counters = self.stream.counters
        run = self.stream.completeness()
        comfort = self.stream.comfort()     # brings comfort_disabled_reason up to date
        disabled = self.stream.comfort_disabled_reason
        if disabled != self._comfort_warned:    # once per run and reason
            self._comfort_warned = disabled
            if disabled is not None:
                self.get_logger().warning(f'live comfort figures disabled: {disabled}')
        incomplete = final and run.samples_seen > 0 and run.complete is False
        level = (DiagnosticStatus.WARN if counters.problems or incomplete or disabled
                 else DiagnosticStatus.OK)
        values = {**counters.as_dict(), **run.as_dict()}
        if disabled:
            values['comfort_disabled_reason'] = disabled
        if incomplete:      # the reset that follows counts this run: say so already
            values['incomplete_runs'] += 1
        if event:
            message = event
        elif incomplete:
            message = f'run ended incomplete: {run.describe()}'
        else:
            message = 'run ended' if final else 'running'
        lag = self.lag.summary()
        hardware_id = self.get_fully_qualified_name()
        self.diag_pub.publish(diagnostic_array(stamp_ns, [
            diagnostic_status(STREAM_STATUS, hardware_id, level, message, values),
            diagnostic_status(LAG_STATUS, hardware_id,
                              DiagnosticStatus.WARN if lag.behind else DiagnosticStatus.OK,
                              lag.describe(), lag.as_dict())]))
        if comfort:
            if not final:
                label, comfort_level = 'running', DiagnosticStatus.OK
            elif incomplete:
                label, comfort_level = 'incomplete', DiagnosticStatus.WARN
            else:
                label, comfort_level = 'final', DiagnosticStatus.OK
            statuses = [diagnostic_status(f'dynamics: ISO 2631-1 Wk {where}', hardware_id,
                                          comfort_level, label, {**figures, **run.as_dict()})
                        for where, figures in comfort.items()]
            self.comfort_pub.publish(diagnostic_array(stamp_ns, statuses))


#: main(): after the run's end, spin until its outputs and final status are acknowledged
#: by every subscriber (afv_interfaces.runner), at most this long.
LINGER_S = 5.0


def main(args: list[str] | None = None) -> int:
    return run_node(DynamicsNode, args, executor=events_executor,
                    until=lambda node: node.finished and node.exit_when_done, linger_s=LINGER_S)
