"""A small Python client of the seat_optimiser node (standard interfaces only).

>>> client = SeatOptimiserClient(node)             # any rclpy node of yours
>>> client.set_request(executor, 'invariant-ga', seed=3)   # method + invariant_ga.seed
>>> client.get_parameters(executor, 'method', 'invariant_ga.seed')
{'method': 'invariant-ga', 'invariant_ga.seed': 3}
>>> client.optimise(executor)                      # -> (accepted, message)
>>> client.wait_result(executor, timeout=60.0)     # -> dict from the latched JSON
>>> client.cancel(executor)                        # -> (was running, message)

Progress messages are collected in ``client.progress`` (dicts of the status values, with
numbers as numbers), results in ``client.results``.
"""
from __future__ import annotations

import json
import time
from collections.abc import Callable, Mapping
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import GetParameters, SetParameters
from rclpy.client import Client
from rclpy.executors import Executor
from rclpy.node import Node
from rclpy.parameter import parameter_value_to_python
from std_msgs.msg import String
from std_srvs.srv import Trigger

from afv_interfaces import names
from afv_interfaces.messages import diagnostic_values
from afv_interfaces.qos import LATCHED, STATUS
from afv_seat_opt.nodes.seat_optimiser_node import NODE_NAME
from afv_seat_opt.settings import REQUEST_TYPES, parameter_prefix

#: Progress values that are numbers ('unknown' -> None).
_NUMBERS = {'run_id': int, 'evaluations': int, 'generations': int, 'best_objective': float,
            'elapsed_s': float}


def _value(v: Any) -> ParameterValue:
    if isinstance(v, bool):
        return ParameterValue(type=ParameterType.PARAMETER_BOOL, bool_value=v)
    if isinstance(v, int):
        return ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=v)
    if isinstance(v, float):
        return ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=v)
    if isinstance(v, str):
        return ParameterValue(type=ParameterType.PARAMETER_STRING, string_value=v)
    if isinstance(v, (list, tuple)) and all(isinstance(x, str) for x in v):
        return ParameterValue(type=ParameterType.PARAMETER_STRING_ARRAY, string_array_value=list(v))
    return ParameterValue(type=ParameterType.PARAMETER_DOUBLE_ARRAY,
                          double_array_value=[float(x) for x in v])


def progress_values(msg: DiagnosticArray) -> list[dict[str, Any]]:
    """The progress statuses of a message as dicts, numbers parsed ('unknown' -> None)."""
    out = []
    for status in msg.status:
        values: dict[str, Any] = dict(diagnostic_values(status))
        for key, kind in _NUMBERS.items():
            if key in values:
                values[key] = None if values[key] == 'unknown' else kind(values[key])
        values['finished'] = values.get('finished') == 'true'
        values['level'] = status.level
        out.append(values)
    return out


class SeatOptimiserClient:
    """Set the request parameters, trigger, follow the progress, cancel, read the result."""

    def __init__(self, node: Node, server: str = NODE_NAME) -> None:
        self.node = node
        self.results: list[dict[str, Any]] = []
        self.progress: list[dict[str, Any]] = []
        self._set = node.create_client(SetParameters, f'/{server}/set_parameters')
        self._get_parameters = node.create_client(GetParameters, f'/{server}/get_parameters')
        self._optimise = node.create_client(Trigger, names.SEAT_OPTIMISE)
        self._cancel = node.create_client(Trigger, names.SEAT_OPTIMISER_CANCEL)
        self._get = node.create_client(Trigger, names.SEAT_OPTIMISER_GET_RESULT)
        node.create_subscription(String, names.SEAT_PARAMETERS,
                                 lambda m: self.results.append(json.loads(m.data)),
                                 LATCHED)
        node.create_subscription(DiagnosticArray, names.SEAT_OPTIMISER_PROGRESS,
                                 lambda m: self.progress.extend(progress_values(m)),
                                 STATUS)

    def _call(self, executor: Executor, client: Client, request: Any, timeout: float) -> Any:
        if not client.wait_for_service(timeout_sec=timeout):
            raise TimeoutError(f'service {client.srv_name} not available')
        future = client.call_async(request)
        executor.spin_until_future_complete(future, timeout_sec=timeout)
        if not future.done():
            raise TimeoutError(f'no answer from {client.srv_name} within {timeout} s')
        return future.result()

    def set_parameters(self, executor: Executor, values: Mapping[str, Any],
                       timeout: float = 5.0) -> list[tuple[bool, str]]:
        """Set parameters by full name (as ``ros2 param set`` does, one by one); returns
        (successful, reason) per parameter.
        """
        req = SetParameters.Request(parameters=[Parameter(name=k, value=_value(v))
                                                for k, v in values.items()])
        res = self._call(executor, self._set, req, timeout)
        return [(r.successful, r.reason) for r in res.results]

    def set_request(self, executor: Executor, method: str, timeout: float = 5.0,
                    **settings: Any) -> list[tuple[bool, str]]:
        """``method`` and settings of that method by name (``travel_limit_m=0.02``)."""
        prefix = parameter_prefix(REQUEST_TYPES[method])
        return self.set_parameters(executor, {'method': method, **{
            prefix + key: value for key, value in settings.items()}}, timeout)

    def get_parameters(self, executor: Executor, *names: str,
                       timeout: float = 5.0) -> dict[str, Any]:
        """The current values of the named parameters (what ``ros2 param get`` shows)."""
        res = self._call(executor, self._get_parameters, GetParameters.Request(names=list(names)),
                         timeout)
        return {n: parameter_value_to_python(v) for n, v in zip(names, res.values, strict=True)}

    def optimise(self, executor: Executor, timeout: float = 5.0) -> tuple[bool, str]:
        res = self._call(executor, self._optimise, Trigger.Request(), timeout)
        return res.success, res.message

    def cancel(self, executor: Executor, timeout: float = 5.0) -> tuple[bool, str]:
        res = self._call(executor, self._cancel, Trigger.Request(), timeout)
        return res.success, res.message

    def get_result(self, executor: Executor, timeout: float = 5.0) -> tuple[bool, str]:
        res = self._call(executor, self._get, Trigger.Request(), timeout)
        return res.success, res.message

    def wait_result(self, executor: Executor, run_id: int | None = None,
                    timeout: float = 60.0) -> dict[str, Any] | None:
        """The latest result (of ``run_id`` if given), spinning until one comes (None: none
        within ``timeout`` s).
        """
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            for r in reversed(self.results):
                if run_id is None or r.get('run_id') == run_id:
                    return r
            executor.spin_once(timeout_sec=0.05)
        return None

    def wait_progress(self, executor: Executor, condition: Callable[[dict[str, Any]], bool],
                      timeout: float = 60.0) -> dict[str, Any] | None:
        """The first progress message that meets ``condition``, spinning until one comes."""
        end = time.monotonic() + timeout
        seen = 0
        while time.monotonic() < end:
            while seen < len(self.progress):
                p = self.progress[seen]
                seen += 1
                if condition(p):
                    return p
            executor.spin_once(timeout_sec=0.05)
        return None

