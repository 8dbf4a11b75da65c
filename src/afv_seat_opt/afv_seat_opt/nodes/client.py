"""A small Python client of the seat_optimiser node (standard interfaces only).

>>> client = SeatOptimiserClient(node)             # any rclpy node of yours
>>> client.set_request(executor, method='invariant-ga', seed=3)
>>> client.get_request(executor, 'method', 'seed')  # -> {'method': 'invariant-ga', 'seed': 3}
>>> client.optimise(executor)                      # -> (accepted, message)
>>> client.wait_result(executor, timeout=60.0)     # -> dict from the latched JSON
"""
from __future__ import annotations

import json
import time
from typing import Any

from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import GetParameters, SetParameters
from rclpy.parameter import parameter_value_to_python
from std_msgs.msg import String
from std_srvs.srv import Trigger

from afv_dynamics import topics
from afv_seat_opt.request_parameters import NODE_NAME, RESULT_SERVICE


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


class SeatOptimiserClient:
    """Set the request parameters, trigger, and read the latched result."""

    def __init__(self, node, server: str = NODE_NAME) -> None:
        self.node = node
        self.results: list[dict[str, Any]] = []
        self._set = node.create_client(SetParameters, f'/{server}/set_parameters')
        self._get_parameters = node.create_client(GetParameters, f'/{server}/get_parameters')
        self._optimise = node.create_client(Trigger, topics.SEAT_OPTIMISE)
        self._get = node.create_client(Trigger, RESULT_SERVICE)
        node.create_subscription(String, topics.SEAT_PARAMETERS,
                                 lambda m: self.results.append(json.loads(m.data)),
                                 topics.LATCHED)

    def _call(self, executor, client, request, timeout: float):
        if not client.wait_for_service(timeout_sec=timeout):
            raise TimeoutError(f'service {client.srv_name} not available')
        future = client.call_async(request)
        executor.spin_until_future_complete(future, timeout_sec=timeout)
        if not future.done():
            raise TimeoutError(f'no answer from {client.srv_name} within {timeout} s')
        return future.result()

    def set_request(self, executor, timeout: float = 5.0, **values) -> list[tuple[bool, str]]:
        """Set parameters by name; returns (successful, reason) per parameter."""
        req = SetParameters.Request(parameters=[Parameter(name=k, value=_value(v))
                                                for k, v in values.items()])
        res = self._call(executor, self._set, req, timeout)
        return [(r.successful, r.reason) for r in res.results]

    def get_request(self, executor, *names: str, timeout: float = 5.0) -> dict[str, Any]:
        """The current values of the named request parameters."""
        res = self._call(executor, self._get_parameters, GetParameters.Request(names=list(names)),
                         timeout)
        return {n: parameter_value_to_python(v) for n, v in zip(names, res.values)}

    def optimise(self, executor, timeout: float = 5.0) -> tuple[bool, str]:
        res = self._call(executor, self._optimise, Trigger.Request(), timeout)
        return res.success, res.message

    def get_result(self, executor, timeout: float = 5.0) -> tuple[bool, str]:
        res = self._call(executor, self._get, Trigger.Request(), timeout)
        return res.success, res.message

    def wait_result(self, executor, run_id: int | None = None, timeout: float = 60.0):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            for r in reversed(self.results):
                if run_id is None or r.get('run_id') == run_id:
                    return r
            executor.spin_once(timeout_sec=0.05)
        return None
