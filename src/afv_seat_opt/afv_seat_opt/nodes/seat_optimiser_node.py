"""seat_optimiser node: Ks/Cs (and Kp/Cp) requests over ROS with standard interfaces only.

Protocol
--------
1. The request is the node's parameters, generated from :mod:`afv_seat_opt.settings`
   (``ros2 param describe`` shows each one's unit, range and default). ``method``
   ('invariant-closed-form' | 'invariant-ga' | 'comfort', default 'invariant-ga') picks it;
   each method's settings live under its namespace:

   * ``invariant_closed_form.*``: method 1, ``occupant_mass_kg`` (ms), ``seat_mass_kg``
     (mt), ``seat_stiffness_n_per_m`` (Kt), ``formula`` ('corrected' | 'as-printed',
     ERRATA 1);
   * ``invariant_ga.*``: method 2, the eq-23 bounds ``occupant_mass_bounds_kg`` ..
     ``seat_stiffness_bounds_n_per_m`` ([low, high]), ``weights`` [b1..b4], ``algorithm``,
     ``population``, ``generations``, ``function_tolerance``, ``stall_generations``,
     ``restarts``, ``seed``;
   * both invariant methods also hold their before/after run: ``base`` ('track': the road
     applied directly to the 2-dof base as the paper did; 'floor': the chassis floor under
     the seat from the 14-dof model of ``preset``), ``preset``, ``road``, ``speed_kmh``,
     ``road_class``, ``road_seed``, ``duration_s`` (unset: default length), ``sample_rate_hz``;
   * ``comfort.*``: ``preset``, ``road``, ``speed_kmh``, ``speeds_kmh``, ``road_class``,
     ``location``, ``travel_limit_m`` (dynamic seat-to-floor stroke),
     ``static_sag_limit_m`` (static sag (m_occupant + m_seat) g / Kp of the seat
     suspension, imposed as Kp >= (m_occupant + m_seat) g / limit; default 0.075 m, an
     engineering default, not a standard; 0 disables), ``variables``, the bounds
     ``seat_stiffness_bounds_n_per_m`` .. ``cushion_damping_bounds_n_s_per_m``,
     ``population``, ``generations``, ``seed``, ``pareto``, ``pareto_population``,
     ``pareto_generations``.

   Each set is checked with the whole request of its method, and a bad one is refused
   with a reason naming the parameter (bounds reversed, negative mass, unknown method...).
   ``request_json`` takes a whole request as JSON (docs/schemas/seat_opt_request.schema.json,
   ``{"method": "comfort", "travel_limit_m": 0.02}``; without "method", the current one):
   its keys are applied to ``method`` and that method's parameters in one atomic set, or the
   whole set is refused (a key that is not a setting of the method, such as a typo
   ``travel_limt_m``, is named), and it then reads back empty: what ``ros2 param get``
   shows is always the request in force.
2. ``std_srvs/Trigger`` on ``names.SEAT_OPTIMISE`` starts a run on a worker thread and
   answers at once: ``success=True, message='accepted: run N (method)'``; while a run is
   going ``success=False, message='busy: run N is running'``. The node logs the run when it
   is accepted and when it ends (result, objective, duration), and keeps answering
   parameter queries and services while it optimises.
3. Progress (``names.SEAT_OPTIMISER_PROGRESS``, diagnostic_msgs/DiagnosticArray, STATUS QoS)
   at :data:`PROGRESS_RATE_HZ` while a run goes and once when it ends: one status named
   'seat_optimiser: run N' with values ``run_id``, ``method``, ``state`` (running | done |
   cancelled | error), ``stage``, ``generations``, ``evaluations``, ``best_objective``
   (exact repr; 'unknown' before there is one), ``objective_name``, ``elapsed_s``; level OK,
   WARN when cancelled, ERROR on an error. Counts never decrease and the best objective never
   worsens; the last message of a done run has the result's objective.
4. ``std_srvs/Trigger`` on ``names.SEAT_OPTIMISER_CANCEL`` stops the running optimisation at
   its next objective evaluation (``'cancelling run N'``; ``success=False, 'idle: no run is
   going'`` when none) and the run ends with a latched result of status 'cancelled'.
5. The result (JSON in ``std_msgs/String``) is published on ``names.SEAT_PARAMETERS``
   with ``LATCHED`` QoS (late joiners get the last one), and is also returned by the
   ``std_srvs/Trigger`` getter ``names.SEAT_OPTIMISER_GET_RESULT`` in ``message`` (success
   False while nothing has finished). Every result has ``status`` ('done' | 'cancelled' |
   'error'), ``run_id``, ``method``, ``request`` (the JSON request that ran), ``duration_s``;
   a done one ``Ks``, ``Cs`` (N/m, N s/m), ``objective``; method 2 adds ``ms``, ``mt``,
   ``Kt``. What Ks, Cs mean depends on the method:

   * invariant methods: the 2-dof Ks, Cs of the paper, i.e. the thigh/pelvis-to-seat
     *cushion* (ERRATA 11), also ``cushion_stiffness``/``cushion_damping``; no ``seat_*``
     key is set.
   * comfort: the optimised *seat suspension* Kp, Cp, equal to ``seat_stiffness``,
     ``seat_damping`` (the keys the dynamics node reads) and ``Kp``, ``Cp``; the cushion is
     ``cushion_stiffness``/``cushion_damping`` (Kth, Cth). Comfort also reports
     ``static_sag_m`` (optimum; nominal under ``nominal``) and which lower bound of Kp was
     in force (``bounds_info``, ``active_bounds``).

   Every done result also states ``road``, ``speed_kmh``, ``preset``, ``improvement_percent``
   and ``before_after`` (see :mod:`afv_seat_opt.requests`).

From a shell on a full ROS install::

    ros2 param set /seat_optimiser method comfort
    ros2 param set /seat_optimiser comfort.travel_limit_m 0.02
    ros2 service call /seat_optimiser/optimise std_srvs/srv/Trigger
    ros2 topic echo /seat_optimiser/progress
    ros2 service call /seat_optimiser/cancel std_srvs/srv/Trigger
    ros2 topic echo --qos-durability transient_local /seat_optimiser/result
"""
from __future__ import annotations

import json
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from std_msgs.msg import String
from std_srvs.srv import Trigger

from afv_interfaces import names
from afv_interfaces.messages import diagnostic_array, diagnostic_status
from afv_interfaces.qos import qos_for
from afv_interfaces.ros_parameters import check_update, current, declare, to_parameters
from afv_interfaces.specs import (
    Settings,
    SpecError,
    fields,
    from_mapping,
    setting,
    unknown_keys_message,
)
from afv_seat_opt.errors import OptimisationCancelled
from afv_seat_opt.progress import Monitor, Progress, ProgressBoard
from afv_seat_opt.requests import run_request, to_json
from afv_seat_opt.settings import (
    METHODS,
    REQUEST_TYPES,
    SeatOptRequest,
    parameter_prefix,
    request_dict,
)

NODE_NAME = names.NODE_SEAT_OPTIMISER
#: Rate of the progress messages while a run goes (Hz).
PROGRESS_RATE_HZ = 4.0
_LEVELS = {'running': DiagnosticStatus.OK, 'done': DiagnosticStatus.OK,
           'cancelled': DiagnosticStatus.WARN, 'error': DiagnosticStatus.ERROR}


@dataclass(frozen=True)
class NodeSettings(Settings):
    """The node's own parameters, beside each method's settings."""

    method: str = setting(
        'invariant-ga', 'the request the optimise service runs; its settings are the '
        'parameters under invariant_closed_form., invariant_ga. or comfort.', choices=METHODS)
    request_json: str = setting(
        '', 'a whole request as JSON (docs/schemas/seat_opt_request.schema.json), applied to '
        'method and that method\'s parameters at once or refused as a whole; reads back empty')


class SeatOptimiserNode(Node):
    """Thin ROS wrapper around :func:`afv_seat_opt.requests.run_request`."""

    executable = 'seat_optimiser_node'

    def __init__(self, **kwargs) -> None:
        super().__init__(NODE_NAME, **kwargs)
        self._lock = threading.Lock()
        self._worker: threading.Thread | None = None
        self._cancel = threading.Event()
        self._run_id = 0
        self._result: str | None = None
        self._board = ProgressBoard()
        self._publish_lock = threading.Lock()
        # Start values (-p, a parameter file) are checked as a whole here; a bad one raises
        # SpecError, which the runner prints in one line.
        start = declare(self, NodeSettings)
        for cls in REQUEST_TYPES.values():
            declare(self, cls, prefix=parameter_prefix(cls))
        self.add_pre_set_parameters_callback(self._expand_request_json)
        self.add_on_set_parameters_callback(self._validate)
        if start.request_json:
            # The start values given beside it (-p, a parameter file) are one set with it: a
            # disagreement is refused here as it is in a running node.
            beside = [p for name, p in self._parameter_overrides.items()
                      if name != 'request_json']
            self._request_json_parameters(start.request_json, beside)
            [outcome] = self.set_parameters([Parameter('request_json',
                                                       value=start.request_json)])
            if not outcome.successful:
                raise SpecError(outcome.reason)
        self._publisher = self.create_publisher(String, names.SEAT_PARAMETERS,
                                                qos_for(names.SEAT_PARAMETERS))
        self._progress = self.create_publisher(DiagnosticArray, names.SEAT_OPTIMISER_PROGRESS,
                                               qos_for(names.SEAT_OPTIMISER_PROGRESS))
        self.create_service(Trigger, names.SEAT_OPTIMISE, self._on_optimise)
        self.create_service(Trigger, names.SEAT_OPTIMISER_CANCEL, self._on_cancel)
        self.create_service(Trigger, names.SEAT_OPTIMISER_GET_RESULT, self._on_get_result)
        # Steady clock: progress is housekeeping, it must not wait for a simulation clock.
        self.create_timer(1.0 / PROGRESS_RATE_HZ, self._publish_progress,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(
            f'ready: {names.SEAT_OPTIMISE}, {names.SEAT_OPTIMISER_CANCEL}, '
            f'{names.SEAT_OPTIMISER_GET_RESULT}; progress on '
            f'{names.SEAT_OPTIMISER_PROGRESS}, result on {names.SEAT_PARAMETERS}')

    # -- parameters ------------------------------------------------------------
    def _request_json_parameters(self, text: str,
                                 beside: Sequence[Parameter] = ()) -> list[Parameter]:
        """The parameters a ``request_json`` value stands for, or :class:`SpecError`.

        ``beside``: the other parameters of the same set. Their ``method`` is the request's
        when it names none; one that the request sets to another value is refused, so that
        what ``ros2 param get`` shows afterwards is the request that runs.
        """
        given = {p.name: p.value for p in beside if p.name != 'request_json'}
        try:
            tree = json.loads(text)
        except json.JSONDecodeError as exc:
            raise SpecError(f'request_json: not valid JSON ({exc})') from None
        if not isinstance(tree, dict):
            raise SpecError('request_json: expected a JSON object {"method": ..., setting: '
                            f'value, ...}}, got {type(tree).__name__}')
        method = tree.get('method', given.get('method', self.get_parameter('method').value))
        if method not in REQUEST_TYPES:
            raise SpecError(f'request_json: method: expected one of {", ".join(METHODS)}, '
                            f'got {method!r}')
        cls = REQUEST_TYPES[method]
        values = {key: value for key, value in tree.items() if key != 'method'}
        names = [f.name for f in fields(cls)]
        unknown = [key for key in values if key not in names]
        if unknown:
            raise SpecError(f'request_json: unknown setting(s) '
                            f'{unknown_keys_message(unknown, ["method", *names])} of method '
                            f'{method}; expected method or one of {", ".join(names)}')
        prefix = parameter_prefix(cls)
        try:
            settings = from_mapping(cls, values, base=current(self, cls, prefix=prefix))
        except SpecError as exc:
            raise SpecError(f'request_json: {exc}') from None
        out = ([Parameter('method', value=method)]
               + to_parameters(cls, {key: getattr(settings, key) for key in values}, prefix))
        for p in out:
            if p.name in given and _plain(given[p.name]) != _plain(p.value):
                raise SpecError(f'request_json: sets {p.name} to {_plain(p.value)!r} and the '
                                f'same request sets it to {_plain(given[p.name])!r}; give '
                                'one of them')
        return out + [Parameter('request_json', value='')]

    def _expand_request_json(self, parameters: list[Parameter]) -> list[Parameter]:
        """Pre-set callback: a valid ``request_json`` becomes the parameters it sets (one
        atomic set; a parameter of the same set that it also sets, to the same value, once);
        an invalid one is left for :meth:`_validate` to refuse with its reason.
        """
        expanded: list[Parameter] = []
        for p in parameters:
            if p.name == 'request_json' and isinstance(p.value, str) and p.value:
                try:
                    expanded = self._request_json_parameters(p.value, parameters)
                    break
                except SpecError:
                    return parameters
        if not expanded:
            return parameters
        names = {q.name for q in expanded}
        return expanded + [p for p in parameters if p.name not in names]

    def _validate(self, parameters: list[Parameter]) -> SetParametersResult:
        for p in parameters:
            if p.name == 'request_json' and isinstance(p.value, str) and p.value:
                try:
                    self._request_json_parameters(p.value, parameters)
                    reason = 'request_json: not applied'      # not reached: expanded before
                except SpecError as exc:
                    reason = str(exc)
                return SetParametersResult(successful=False, reason=reason)
        outcome = check_update(self, NodeSettings, parameters)
        for cls in REQUEST_TYPES.values():
            if not outcome.successful:
                break
            outcome = check_update(self, cls, parameters, prefix=parameter_prefix(cls))
        return outcome

    def request(self) -> SeatOptRequest:
        """The request in force: the settings of the current ``method``."""
        cls = REQUEST_TYPES[self.get_parameter('method').value]
        return current(self, cls, prefix=parameter_prefix(cls))

    # -- services --------------------------------------------------------------
    def _on_optimise(self, request, response):
        with self._lock:
            if self._worker is not None and self._worker.is_alive():
                response.success = False
                response.message = f'busy: run {self._run_id} is running'
                return response
            settings = self.request()      # valid: every set was checked
            self._run_id += 1
            run_id = self._run_id
            self._cancel = threading.Event()
            self._worker = threading.Thread(target=self._work,
                                            args=(run_id, settings, self._cancel),
                                            daemon=True, name=f'seat-opt-{run_id}')
            self._worker.start()
        self.get_logger().info(f'run {run_id} accepted: {settings.method} '
                               f'({_changed_settings(settings)})')
        response.success = True
        response.message = f'accepted: run {run_id} ({settings.method})'
        return response

    def _on_cancel(self, request, response):
        with self._lock:
            running = self._worker is not None and self._worker.is_alive()
            if running:
                self._cancel.set()
            run_id = self._run_id
        response.success = running
        response.message = f'cancelling run {run_id}' if running else 'idle: no run is going'
        if running:
            self.get_logger().info(f'run {run_id}: cancel requested')
        return response

    def _on_get_result(self, request, response):
        with self._lock:
            running = self._worker is not None and self._worker.is_alive()
            result = self._result
        response.success = result is not None and not running
        response.message = (result if response.success else
                            f'running: run {self._run_id}' if running else 'no result yet')
        return response

    # -- the run ------------------------------------------------------------------
    def _work(self, run_id: int, settings: SeatOptRequest, cancel: threading.Event) -> None:
        method = settings.method
        start = time.monotonic()

        def report(progress: Progress) -> None:
            self._board.post((run_id, method, 'done' if progress.finished else 'running',
                              progress))

        monitor = Monitor(report, cancel)
        request = request_dict(settings)
        try:
            result = run_request(settings, monitor=monitor)
            result.update(status='done', run_id=run_id, request=request)
        except OptimisationCancelled as exc:
            result = {'status': 'cancelled', 'run_id': run_id, 'method': method,
                      'request': request, 'reason': str(exc),
                      'evaluations': monitor.evaluations, 'best_objective': monitor.best}
            self._board.post((run_id, method, 'cancelled', monitor.snapshot(finished=True)))
        except Exception as exc:   # noqa: BLE001 - a bad run must not kill the node
            result = {'status': 'error', 'run_id': run_id, 'error': str(exc),
                      'method': method, 'request': request}
            self._board.post((run_id, method, 'error', monitor.snapshot(finished=True)))
        result['duration_s'] = time.monotonic() - start
        self._publish_progress()          # the last progress goes out before the result
        text = to_json(result)
        with self._lock:
            self._result = text
        self._log_end(result, monitor)
        try:
            self._publisher.publish(String(data=text))
        except Exception as exc:   # noqa: BLE001 - context shut down while running
            self.get_logger().warning(f'could not publish run {run_id}: {exc}')

    def _log_end(self, result: dict[str, Any], monitor: Monitor) -> None:
        head = (f"run {result['run_id']} {result['status']} after "
                f"{result['duration_s']:.1f} s ({result['method']}, {monitor.evaluations} "
                f'evaluations')
        log = self.get_logger()
        if result['status'] == 'done':
            objective = result.get('objective')
            log.info(f"{head}): Ks {result['Ks']:.6g} N/m, Cs {result['Cs']:.6g} N s/m, "
                     + ('objective none' if objective is None else
                        f"objective {objective:.6g} {result.get('objective_name', '')}".rstrip()))
        elif result['status'] == 'cancelled':
            best = monitor.best
            log.warning(f'{head}): cancelled, best objective so far '
                        + ('none' if best is None else f'{best:.6g}'))
        else:
            log.error(f"{head}): failed: {result['error']}")

    def _publish_progress(self) -> None:
        """Publish the latest progress if it is new (timer, and the worker at the end)."""
        with self._publish_lock:
            item = self._board.take()
            if item is None:
                return
            run_id, method, state, progress = item
            values = {'run_id': run_id, 'method': method, 'state': state,
                      **progress.as_dict()}
            message = (f'{state}: {progress.stage}, {progress.evaluations} evaluations, '
                       f'{progress.elapsed_s:.1f} s')
            status = diagnostic_status(f'{NODE_NAME}: run {run_id}',
                                       self.get_fully_qualified_name(), _LEVELS[state],
                                       message, values)
            try:
                self._progress.publish(diagnostic_array(self.get_clock().now().nanoseconds,
                                                        [status]))
            except Exception:   # noqa: BLE001 - context shut down while running
                pass

    def wait_idle(self, timeout: float | None = None) -> bool:
        worker = self._worker
        if worker is not None:
            worker.join(timeout)
            return not worker.is_alive()
        return True

    def close(self) -> None:
        """At shutdown: stop a running optimisation (the runner calls this)."""
        self._cancel.set()
        self.wait_idle(5.0)


def _plain(value):
    """A parameter value for comparing and showing (arrays as lists)."""
    return value if isinstance(value, (str, bool, int, float)) else list(value)


def _changed_settings(settings: SeatOptRequest) -> str:
    """'seed=2, generations=100' (what differs from the defaults) or 'defaults'."""
    defaults = type(settings)().to_dict()
    changed = [f'{k}={v}' for k, v in settings.to_dict().items() if v != defaults[k]]
    return ', '.join(changed) or 'defaults'


def main(args: list[str] | None = None) -> int:
    from afv_interfaces.runner import run_node
    # Two threads: a long optimisation must not block parameter and service calls.
    return run_node(SeatOptimiserNode, args,
                    executor=lambda: MultiThreadedExecutor(num_threads=2))
