"""seat_optimiser node: Ks/Cs (and Kp/Cp) requests over ROS with standard interfaces only.

Protocol
--------
1. The request is the node's parameters (``ros2 param set /seat_optimiser ...``):
   ``method`` ('invariant-closed-form' | 'invariant-ga' | 'comfort'), ``ms``, ``mt``, ``Kt``
   and ``formula`` ('corrected' | 'as-printed', ERRATA 1) (method 1), ``bounds_ms`` ..
   ``bounds_Kt`` ([low, high], eq 23), ``weights`` [b1..b4], ``algorithm``, ``population``,
   ``generations``, ``restarts``, ``seed`` (method 2), ``base`` ('track': the road applied
   directly to the 2-dof base as the paper did; 'floor': the chassis floor under the seat
   from the 14-dof model of ``preset``) with ``preset``, ``road``, ``speed_kmh``,
   ``road_class``, ``road_seed`` for the before/after run of both invariant methods,
   ``preset``, ``road``, ``speed_kmh``, ``speeds_kmh``, ``road_class``, ``location``,
   ``travel_limit`` (m, dynamic seat-to-floor stroke), ``static_sag_limit`` (m, static sag
   (m_occupant + m_seat) g / Kp of the seat suspension, imposed as the lower bound
   Kp >= (m_occupant + m_seat) g / limit; default 0.075 m, an engineering default for a
   mechanical suspension seat, not a standard; 0 disables), ``optimise_cushion``,
   ``bounds_seat_stiffness`` .. ``bounds_cushion_damping`` (comfort). Each set is validated
   by the on-set callback and a bad value is refused with a reason naming it (bounds
   reversed, negative mass, unknown method...). ``request_json`` (a JSON object) may
   override any of them in one set; a key that is not a request parameter (a typo such as
   ``metod``) is refused with a reason naming it.
2. ``std_srvs/Trigger`` on ``topics.SEAT_OPTIMISE`` starts a run on a worker thread and
   answers at once: ``success=True, message='accepted: run N'``; while a run is going
   ``success=False, message='busy: run N is running'``; a request that fails validation
   ``success=False, message='invalid: <reason>'``. The node keeps answering parameter
   queries and services while it optimises.
3. The result (JSON in ``std_msgs/String``) is published on ``topics.SEAT_PARAMETERS``
   with ``topics.LATCHED`` QoS (late joiners get the last one), and is also returned by the
   ``std_srvs/Trigger`` getter ``/seat_optimiser/get_result`` in ``message`` (success False
   while nothing has finished). Every result has ``status`` ('done' | 'error'), ``run_id``,
   ``method``, ``Ks``, ``Cs`` (N/m, N s/m), ``objective``; method 2 adds ``ms``, ``mt``,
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

    ros2 param set /seat_optimiser method invariant-ga
    ros2 service call /seat_optimiser/optimise std_srvs/srv/Trigger
    ros2 topic echo --qos-durability transient_local /seat_optimiser/result
"""
from __future__ import annotations

import threading
from typing import Any

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node
from std_msgs.msg import String
from std_srvs.srv import Trigger

from afv_dynamics import topics
from afv_seat_opt.errors import SeatOptError
from afv_seat_opt.request_parameters import (DEFAULTS, NODE_NAME, RESULT_SERVICE, check_value,
                                             describe, precheck, request_from_values)


class SeatOptimiserNode(Node):
    """Thin ROS wrapper around :func:`afv_seat_opt.requests.run_request`."""

    executable = 'seat_optimiser_node'

    def __init__(self, **kwargs) -> None:
        super().__init__(NODE_NAME, **kwargs)
        self._lock = threading.Lock()
        self._worker: threading.Thread | None = None
        self._run_id = 0
        self._result: str | None = None
        self.add_on_set_parameters_callback(self._validate)
        for name, default in DEFAULTS.items():
            desc = ParameterDescriptor(description=describe(name))
            if name in ('ms', 'mt', 'Kt', 'speed_kmh', 'travel_limit'):
                desc.floating_point_range = [FloatingPointRange(
                    from_value=1e-9, to_value=1e12, step=0.0)]
            elif name == 'static_sag_limit':
                desc.floating_point_range = [FloatingPointRange(
                    from_value=0.0, to_value=1e12, step=0.0)]
            elif name in ('population', 'generations', 'restarts', 'comfort_population',
                          'comfort_generations'):
                desc.integer_range = [IntegerRange(from_value=1, to_value=100000, step=1)]
            self.declare_parameter(name, default, desc)
        self._publisher = self.create_publisher(String, topics.SEAT_PARAMETERS,
                                                topics.LATCHED)
        self.create_service(Trigger, topics.SEAT_OPTIMISE, self._on_optimise)
        self.create_service(Trigger, RESULT_SERVICE, self._on_get_result)
        self.get_logger().info(f'ready: {topics.SEAT_OPTIMISE}, {RESULT_SERVICE}, '
                               f'result on {topics.SEAT_PARAMETERS}')

    # -- parameters ------------------------------------------------------------
    def _validate(self, params) -> SetParametersResult:
        for p in params:
            if p.name not in DEFAULTS:
                continue
            try:
                check_value(p.name, p.value)
            except (SeatOptError, TypeError) as exc:
                return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    def _values(self) -> dict[str, Any]:
        return {name: self.get_parameter(name).value for name in DEFAULTS}

    # -- services --------------------------------------------------------------
    def _on_optimise(self, request, response):
        with self._lock:
            if self._worker is not None and self._worker.is_alive():
                response.success = False
                response.message = f'busy: run {self._run_id} is running'
                return response
            try:
                req = request_from_values(self._values())
                precheck(req)
            except (SeatOptError, ValueError, KeyError, TypeError) as exc:
                response.success = False
                response.message = f'invalid: {exc}'
                return response
            self._run_id += 1
            run_id = self._run_id
            self._worker = threading.Thread(target=self._work, args=(run_id, req),
                                            daemon=True, name=f'seat-opt-{run_id}')
            self._worker.start()
        response.success = True
        response.message = f'accepted: run {run_id} ({req["method"]})'
        return response

    def _on_get_result(self, request, response):
        with self._lock:
            running = self._worker is not None and self._worker.is_alive()
            result = self._result
        response.success = result is not None and not running
        response.message = (result if response.success else
                            f'running: run {self._run_id}' if running else 'no result yet')
        return response

    def _work(self, run_id: int, req: dict[str, Any]) -> None:
        from afv_seat_opt.requests import run_request
        from afv_seat_opt.requests import to_json
        try:
            result = run_request(req)
            result.update(status='done', run_id=run_id, request=req)
        except Exception as exc:   # noqa: BLE001 - a bad run must not kill the node
            self.get_logger().error(f'run {run_id} failed: {exc}')
            result = {'status': 'error', 'run_id': run_id, 'error': str(exc),
                      'method': req.get('method'), 'request': req}
        text = to_json(result)
        with self._lock:
            self._result = text
        try:
            self._publisher.publish(String(data=text))
        except Exception as exc:   # noqa: BLE001 - context shut down while running
            self.get_logger().warning(f'could not publish run {run_id}: {exc}')

    def wait_idle(self, timeout: float | None = None) -> bool:
        worker = self._worker
        if worker is not None:
            worker.join(timeout)
            return not worker.is_alive()
        return True


def main(args: list[str] | None = None) -> int:
    from afv_dynamics.nodes.runner import run_node
    # Two threads: a long optimisation must not block parameter and service calls.
    return run_node(SeatOptimiserNode, args,
                    executor=lambda: MultiThreadedExecutor(num_threads=2))
