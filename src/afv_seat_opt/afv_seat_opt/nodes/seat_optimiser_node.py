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
   ``travel_limit``, ``optimise_cushion``, ``bounds_seat_stiffness`` ..
   ``bounds_cushion_damping`` (comfort). Each set is validated by the on-set callback and a
   bad value is refused with a reason naming it (bounds reversed, negative mass, unknown
   method...). ``request_json`` (a JSON object) may override any of them in one set.
2. ``std_srvs/Trigger`` on ``topics.SEAT_OPTIMISE`` starts a run on a worker thread and
   answers at once: ``success=True, message='accepted: run N'``; while a run is going
   ``success=False, message='busy: run N is running'``; a request that fails validation
   ``success=False, message='invalid: <reason>'``. The node keeps answering parameter
   queries and services while it optimises.
3. The result (JSON in ``std_msgs/String``) is published on ``topics.SEAT_PARAMETERS``
   with ``topics.LATCHED`` QoS (late joiners get the last one), and is also returned by the
   ``std_srvs/Trigger`` getter ``/seat_optimiser/get_result`` in ``message`` (success False
   while nothing has finished). Every result has ``status`` ('done' | 'error'), ``run_id``,
   ``method``, ``Ks``, ``Cs``, ``objective``; method 2 adds ``ms``, ``mt``, ``Kt``; comfort
   adds ``seat_stiffness``, ``seat_damping`` (N/m, N s/m; the keys the dynamics node reads).
   Invariant-method Ks/Cs are 2-dof cushion values (ERRATA 11) and set no ``seat_*`` key.
   Every done result also states ``road``, ``speed_kmh``, ``preset``, ``improvement_percent``
   and ``before_after`` (see :mod:`afv_seat_opt.requests`).

From a shell on a full ROS install::

    ros2 param set /seat_optimiser method invariant-ga
    ros2 service call /seat_optimiser/optimise std_srvs/srv/Trigger
    ros2 topic echo --qos-durability transient_local /seat_optimiser/result
"""
from __future__ import annotations

import functools
import json
import math
import threading
from typing import Any

from afv_seat_opt.errors import SeatOptError
from afv_seat_opt.requests import METHODS

RESULT_SERVICE = '/seat_optimiser/get_result'
NODE_NAME = 'seat_optimiser'
M2_VARIABLES = ('ms', 'mt', 'Cs', 'Ks', 'Kt')
COMFORT_VARIABLES = ('seat_stiffness', 'seat_damping', 'cushion_stiffness', 'cushion_damping')

_DEFAULTS: dict[str, Any] = {
    'method': 'invariant-ga', 'ms': 61.0, 'mt': 10.0, 'Kt': 90000.0, 'formula': 'corrected',
    'base': 'track', 'road_seed': 0,
    'bounds_ms': [60.0, 62.0], 'bounds_mt': [8.0, 12.0], 'bounds_Cs': [1980.0, 2970.0],
    'bounds_Ks': [39472.0, 59208.0], 'bounds_Kt': [72000.0, 108000.0],
    'weights': [1.0, 1.0, 1.0, 1.0], 'algorithm': 'ga', 'population': 50,
    'generations': 5000, 'restarts': 1, 'seed': 1,
    'preset': 'plausible', 'road': 'paper-track', 'speed_kmh': 40.0,
    'speeds_kmh': [20.0, 30.0, 40.0, 50.0], 'road_class': 'C', 'location': 'seat',
    'travel_limit': 0.05, 'optimise_cushion': False,
    'bounds_seat_stiffness': [5000.0, 200000.0], 'bounds_seat_damping': [50.0, 5000.0],
    'bounds_cushion_stiffness': [10000.0, 150000.0], 'bounds_cushion_damping': [200.0, 5000.0],
    'comfort_population': 10, 'comfort_generations': 25, 'request_json': '',
}
_CHOICES = {'method': METHODS, 'algorithm': ('ga', 'de'), 'road': ('paper-track', 'iso8608'),
            'base': ('track', 'floor'), 'formula': ('corrected', 'as-printed'),
            'location': ('seat', 'head'), 'road_class': tuple('ABCDEFGH')}


def check_value(name: str, value: Any) -> None:
    """Raise :class:`SeatOptError` if ``value`` is not acceptable for parameter ``name``."""
    if name in _CHOICES:
        if value not in _CHOICES[name]:
            raise SeatOptError(f'{name}: expected one of {_CHOICES[name]}, got {value!r}')
    elif name.startswith('bounds_'):
        pair = list(value)
        if len(pair) != 2 or not all(math.isfinite(v) for v in pair):
            raise SeatOptError(f'{name}: expected [low, high], got {pair!r}')
        if pair[0] <= 0:
            raise SeatOptError(f'{name}: expected a positive lower bound, got {pair[0]!r}')
        if pair[0] > pair[1]:
            raise SeatOptError(f'{name}: lower bound {pair[0]!r} is above upper bound '
                               f'{pair[1]!r}')
    elif name in ('ms', 'mt', 'Kt', 'speed_kmh', 'travel_limit'):
        if not (math.isfinite(value) and value > 0):
            raise SeatOptError(f'{name}: expected a positive number, got {value!r}')
    elif name == 'weights':
        w = list(value)
        if len(w) != 4 or any(not math.isfinite(v) or v < 0 for v in w) or not any(w):
            raise SeatOptError(f'weights: expected four numbers b1..b4 >= 0, not all 0, '
                               f'got {w!r}')
    elif name == 'speeds_kmh':
        if not list(value) or any(not (math.isfinite(v) and v > 0) for v in value):
            raise SeatOptError(f'speeds_kmh: expected positive speeds, got {list(value)!r}')
    elif name in ('population', 'generations', 'restarts', 'comfort_population',
                  'comfort_generations'):
        if value < 1:
            raise SeatOptError(f'{name}: expected an integer >= 1, got {value!r}')
    elif name in ('seed', 'road_seed'):
        if value < 0:
            raise SeatOptError(f'{name}: expected an integer >= 0, got {value!r}')
    elif name == 'request_json':
        if value:
            try:
                tree = json.loads(value)
            except json.JSONDecodeError as exc:
                raise SeatOptError(f'request_json: not valid JSON: {exc}') from None
            if not isinstance(tree, dict):
                raise SeatOptError('request_json: expected a JSON object')
            for key, item in tree.items():
                if key in _DEFAULTS and key != 'request_json':
                    check_value(key, item)


def request_from_values(values: dict[str, Any]) -> dict[str, Any]:
    """The core request (see :mod:`afv_seat_opt.requests`) from parameter values."""
    values = dict(values)
    if values.get('request_json'):
        values.update(json.loads(values['request_json']))
    method = values['method']
    req: dict[str, Any] = {'method': method, 'seed': int(values['seed'])}
    if method in ('invariant-closed-form', 'invariant-ga'):
        req.update(base=values['base'], preset=values['preset'], road=values['road'],
                   speed_kmh=float(values['speed_kmh']), road_class=values['road_class'],
                   road_seed=int(values['road_seed']))
    if method == 'invariant-closed-form':
        req.update(ms=float(values['ms']), mt=float(values['mt']), Kt=float(values['Kt']),
                   formula=values['formula'])
    elif method == 'invariant-ga':
        req.update(bounds={k: list(values[f'bounds_{k}']) for k in M2_VARIABLES},
                   weights=list(values['weights']), algorithm=values['algorithm'],
                   population=int(values['population']), generations=int(values['generations']),
                   restarts=int(values['restarts']))
    else:
        names = list(COMFORT_VARIABLES if values['optimise_cushion'] else COMFORT_VARIABLES[:2])
        req.update(preset=values['preset'], road=values['road'],
                   speed_kmh=float(values['speed_kmh']),
                   speeds_kmh=[float(v) for v in values['speeds_kmh']],
                   road_class=values['road_class'], location=values['location'],
                   travel_limit=float(values['travel_limit']), variables=names,
                   bounds={k: list(values[f'bounds_{k}']) for k in names},
                   population=int(values['comfort_population']),
                   generations=int(values['comfort_generations']))
    return req


@functools.lru_cache(maxsize=1)
def _make_node_class():
    from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                    SetParametersResult)
    from rclpy.node import Node
    from std_msgs.msg import String
    from std_srvs.srv import Trigger

    from afv_dynamics import topics

    class SeatOptimiserNode(Node):
        """Thin ROS wrapper around :func:`afv_seat_opt.requests.run_request`."""

        def __init__(self, **kwargs) -> None:
            super().__init__(NODE_NAME, **kwargs)
            self._lock = threading.Lock()
            self._worker: threading.Thread | None = None
            self._run_id = 0
            self._result: str | None = None
            self.add_on_set_parameters_callback(self._validate)
            for name, default in _DEFAULTS.items():
                desc = ParameterDescriptor(description=_describe(name))
                if name in ('ms', 'mt', 'Kt', 'speed_kmh', 'travel_limit'):
                    desc.floating_point_range = [FloatingPointRange(
                        from_value=1e-9, to_value=1e12, step=0.0)]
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
                if p.name not in _DEFAULTS:
                    continue
                try:
                    check_value(p.name, p.value)
                except (SeatOptError, TypeError) as exc:
                    return SetParametersResult(successful=False, reason=str(exc))
            return SetParametersResult(successful=True)

        def _values(self) -> dict[str, Any]:
            return {name: self.get_parameter(name).value for name in _DEFAULTS}

        # -- services --------------------------------------------------------------
        def _on_optimise(self, request, response):
            with self._lock:
                if self._worker is not None and self._worker.is_alive():
                    response.success = False
                    response.message = f'busy: run {self._run_id} is running'
                    return response
                try:
                    req = request_from_values(self._values())
                    _precheck(req)
                except (SeatOptError, ValueError, KeyError) as exc:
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

    return SeatOptimiserNode


def _precheck(req: dict[str, Any]) -> None:
    """Cheap checks before a worker starts (full validation happens in the core)."""
    if req['method'] not in METHODS:
        raise SeatOptError(f'method: expected one of {METHODS}, got {req["method"]!r}')
    for name, pair in (req.get('bounds') or {}).items():
        check_value(f'bounds_{name}', pair)


def _describe(name: str) -> str:
    return {
        'method': "'invariant-closed-form' (eq 17), 'invariant-ga' (eqs 18-23), 'comfort'",
        'ms': 'method 1: occupant (sprung) mass ms [kg]',
        'mt': 'method 1: seat (unsprung) mass mt [kg]',
        'Kt': 'method 1: seat spring Kt [N/m]',
        'weights': 'method 2: b1..b4 of eq 18',
        'travel_limit': 'comfort: seat travel limit |Yp - floor| [m]',
        'speed_kmh': 'vehicle speed [km/h] (comfort on the paper track; invariant methods: '
                     'the before/after run)',
        'base': "invariant methods: 2-dof base, 'track' (road applied directly, as the paper) "
                "or 'floor' (chassis floor under the seat from the 14-dof model of preset)",
        'formula': "method 1: 'corrected' ((ms+mt)^4, ERRATA 1) or 'as-printed' ((ms mt)^4)",
        'road_seed': 'invariant methods on iso8608: seed of the road realisation',
        'request_json': 'optional JSON object overriding any request parameter',
    }.get(name, name.replace('_', ' '))


def __getattr__(name: str):
    if name == 'SeatOptimiserNode':
        return _make_node_class()
    raise AttributeError(name)


def main(args: list[str] | None = None) -> None:
    from afv_dynamics.nodes.runner import node_cli
    args = node_cli(args, __doc__, 'seat_optimiser_node')
    import rclpy
    from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor
    rclpy.init(args=args)
    node = None
    try:
        node = _make_node_class()()
        executor = MultiThreadedExecutor(num_threads=2)
        executor.add_node(node)
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
