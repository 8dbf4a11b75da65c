"""The contract's table of every node's parameters is what the nodes declare.

``afv_interfaces.parameter_table.PARAMETERS`` tells a node which keys of a shared ``/**``
parameter file belong to another node of the graph (and of which type): it must not go
stale. This test builds every node as the runner does (with ``strict_parameters``) and
compares. When a node declares a parameter more or less, rewrite the table with

    .venv/bin/python tests/test_parameter_table.py
"""
from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import pytest

TABLE = (Path(__file__).resolve().parents[1] / 'src' / 'afv_interfaces' / 'afv_interfaces'
         / 'parameter_table.py')
HEADER = '''"""Every parameter of every node of the graph, with its type (generated: do not edit).

Node name -> parameter name -> type ('double', 'string_array', ...; 'any': dynamically typed,
:data:`afv_interfaces.start_parameters.TYPE_NAMES`), as each node declares them when the
runner starts it (with ``strict_parameters``); the runner checks a node's start parameters
against them before it builds the node. ``tests/test_parameter_table.py`` checks them
against the nodes and rewrites it: ``.venv/bin/python tests/test_parameter_table.py``.
"""
'''


def declared_by_every_node(tmp: Path) -> dict[str, dict[str, str]]:
    """Node name -> {parameter: type} as each node declares them under the runner."""
    from afv_data.bags import BagWriter
    from afv_data.bags.messages import imu_bytes
    from rclpy.parameter import Parameter

    from afv_dynamics.nodes.dynamics_node import DynamicsNode
    from afv_interfaces.ros_parameters import declare, declared_types
    from afv_interfaces.start_parameters import StartParameterSettings
    from afv_interfaces.testing import ros_context
    from afv_ride.nodes.daq_replay_node import DaqReplayNode
    from afv_ride.nodes.live_view_node import LiveViewNode
    from afv_ride.nodes.recorder_node import RecorderNode
    from afv_seat_opt.nodes.seat_optimiser_node import SeatOptimiserNode
    from afv_terrain.nodes.terrain_node import TerrainNode

    with BagWriter(tmp / 'daq') as writer:
        writer.add_topic('/daq/seat/imu', 'sensor_msgs/msg/Imu')
        writer.write('/daq/seat/imu', 10**9, imu_bytes(10**9, 0.1, 'crew_seat'))
    builders = [
        lambda ctx: TerrainNode(context=ctx, parameter_overrides=[
            Parameter('start_delay_s', value=60.0)]),
        lambda ctx: DynamicsNode(context=ctx),
        lambda ctx: RecorderNode(context=ctx, parameter_overrides=[
            Parameter('bag_path', value=str(tmp / 'rec'))]),
        lambda ctx: DaqReplayNode(context=ctx, parameter_overrides=[
            Parameter('bag_path', value=str(writer.path)),
            Parameter('wait_for_subscribers', value=1)]),
        lambda ctx: SeatOptimiserNode(context=ctx),
        lambda ctx: LiveViewNode(context=ctx, parameter_overrides=[
            Parameter('port', value=0)]),
    ]
    table, executables = {}, {}
    with ros_context() as ctx:
        for build in builders:
            node = build(ctx)
            try:
                declare(node, StartParameterSettings)        # as the runner does
                table[node.get_name()] = declared_types(node)
                executables[type(node).executable] = node.get_name()
            finally:
                close = getattr(node, 'close', None)
                if callable(close):
                    close()
                node.destroy_node()
    return dict(sorted(executables.items())), dict(sorted(table.items()))


def table_text(executables: dict[str, str], table: dict[str, dict[str, str]]) -> str:
    lines = [HEADER, '#: The node each executable runs (its name before any remapping).',
             'EXECUTABLES: dict[str, str] = {']
    lines.extend(f'    {exe!r}: {node!r},' for exe, node in executables.items())
    lines += ['}', '', '#: Every parameter of each node, with its type.',
              'PARAMETERS: dict[str, dict[str, str]] = {']
    for node, types in sorted(table.items()):
        lines.append(f'    {node!r}: {{')
        lines.extend(f'        {name!r}: {kind!r},' for name, kind in sorted(types.items()))
        lines.append('    },')
    lines.append('}')
    return '\n'.join(lines) + '\n'


@pytest.mark.ros
def test_the_table_is_what_every_node_declares(tmp_path):
    from afv_interfaces.names import NODE_NAMES
    from afv_interfaces.parameter_table import EXECUTABLES, PARAMETERS
    executables, declared = declared_by_every_node(tmp_path)
    assert set(declared) == set(NODE_NAMES)
    assert EXECUTABLES == executables, ('afv_interfaces/parameter_table.py is stale; rewrite '
                                        'it with `.venv/bin/python tests/test_parameter_table.py`')
    stale = {node: {'declared, not in the table': sorted(set(types) - set(PARAMETERS.get(
                        node, {}))),
                    'in the table, not declared': sorted(set(PARAMETERS.get(node, {}))
                                                         - set(types)),
                    'other type': sorted(n for n in types if n in PARAMETERS.get(node, {})
                                         and PARAMETERS[node][n] != types[n])}
             for node, types in declared.items() if PARAMETERS.get(node) != types}
    assert not stale, ('afv_interfaces/parameter_table.py is stale; rewrite it with '
                       f'`.venv/bin/python tests/test_parameter_table.py`: {stale}')
    assert all('strict_parameters' in types for types in PARAMETERS.values())


if __name__ == '__main__':
    import os
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    with tempfile.TemporaryDirectory() as tmp:
        TABLE.write_text(table_text(*declared_by_every_node(Path(tmp))))
    print(f'wrote {TABLE}', file=sys.stderr)
