"""Every declared parameter of every node is one that `ros2 param get/dump` can show.

`ros2 param dump NODE` asks ``NODE/list_parameters`` for the names, then
``NODE/get_parameters`` for all of them at once; `ros2 param get NODE NAME` asks
``get_parameters`` for one. A parameter declared with a type but no value makes rclpy
answer the whole request with nothing (`ros__parameters: {}`, "Parameter not set"), so
here a client calls both services of each node the same way and needs one value per name:
of the declared type, or, for an optional setting (``float | None``: the preset's seat,
the default duration), no value (NOT_SET) of a dynamically typed parameter.
"""
from __future__ import annotations

import pytest
from afv_data.bags import BagWriter
from afv_data.bags.messages import imu_bytes
from rcl_interfaces.msg import ParameterType
from rcl_interfaces.srv import DescribeParameters, GetParameters, ListParameters
from rclpy.node import Node
from rclpy.parameter import Parameter

from afv_dynamics.nodes.dynamics_node import DynamicsNode
from afv_interfaces.testing import executor_with, ros_context, spin_until
from afv_ride.nodes.daq_replay_node import DaqReplayNode
from afv_ride.nodes.recorder_node import RecorderNode
from afv_seat_opt.nodes.seat_optimiser_node import SeatOptimiserNode
from afv_terrain.nodes.terrain_node import TerrainNode

pytestmark = pytest.mark.ros


def _optional(cls, prefix: str = '') -> list[str]:
    from afv_interfaces.specs import fields
    return [prefix + f.name for f in fields(cls) if f.optional]


def _optional_parameters() -> dict[str, list[str]]:
    """The parameters of each node declared without a value: its optional settings."""
    from afv_dynamics.settings import ModelSettings
    from afv_seat_opt.settings import REQUEST_TYPES, parameter_prefix
    return {'dynamics': _optional(ModelSettings),
            'seat_optimiser': [n for cls in REQUEST_TYPES.values()
                               for n in _optional(cls, parameter_prefix(cls))]}


OPTIONAL = _optional_parameters()


def _call(ex, client, request, timeout=20.0):
    assert spin_until(ex, client.service_is_ready, timeout), f'{client.srv_name} not found'
    future = client.call_async(request)
    assert spin_until(ex, future.done, timeout), f'{client.srv_name}: no answer'
    return future.result()


def _replay_bag(tmp_path):
    with BagWriter(tmp_path / 'daq') as writer:
        writer.add_topic('/daq/seat/imu', 'sensor_msgs/msg/Imu')
        for i in range(3):
            writer.write('/daq/seat/imu', 10**9 + i * 10**6,
                         imu_bytes(10**9 + i * 10**6, 0.1 * i, 'crew_seat'))
    return writer.path


def test_every_declared_parameter_has_a_value_through_the_services(tmp_path):
    with ros_context() as ctx:
        nodes = [
            RecorderNode(context=ctx, parameter_overrides=[
                Parameter('bag_path', value=str(tmp_path / 'rec'))]),
            TerrainNode(context=ctx),
            DynamicsNode(context=ctx),
            DaqReplayNode(context=ctx, parameter_overrides=[
                Parameter('bag_path', value=str(_replay_bag(tmp_path)))]),
            SeatOptimiserNode(context=ctx),
        ]
        client = Node('param_client', context=ctx)
        with executor_with(ctx, client, *nodes) as ex:
            for node in nodes:
                name = node.get_fully_qualified_name()
                names = _call(ex, client.create_client(
                    ListParameters, f'{name}/list_parameters'),
                    ListParameters.Request()).result.names
                assert 'use_sim_time' in names and len(names) > 1, (name, names)
                # `ros2 param dump`: every name in one request
                values = _call(ex, client.create_client(
                    GetParameters, f'{name}/get_parameters'),
                    GetParameters.Request(names=names)).values
                assert len(values) == len(names), (name, len(values), len(names))
                described = _call(ex, client.create_client(
                    DescribeParameters, f'{name}/describe_parameters'),
                    DescribeParameters.Request(names=names)).descriptors
                # unset: only the optional settings, declared dynamically typed
                unset = [n for n, v, d in zip(names, values, described, strict=True)
                         if v.type == ParameterType.PARAMETER_NOT_SET]
                assert set(unset) == set(OPTIONAL.get(node.get_name(), ())), (name, unset)
                assert all(d.dynamic_typing for n, d in zip(names, described, strict=True)
                           if n in unset), name
                # each value has the type its descriptor declares (statically typed)
                wrong = [(n, v.type, d.type)
                         for n, v, d in zip(names, values, described, strict=True)
                         if not d.dynamic_typing and v.type != d.type]
                assert not wrong, (name, wrong)
            # `ros2 param get /recorder topics`: an empty string array, "record everything"
            (topics,) = _call(ex, client.create_client(
                GetParameters, '/recorder/get_parameters'),
                GetParameters.Request(names=['topics'])).values
            assert topics.type == ParameterType.PARAMETER_STRING_ARRAY
            assert list(topics.string_array_value) == []
            for node in nodes:
                close = getattr(node, 'close', None)
                if callable(close):
                    close()
