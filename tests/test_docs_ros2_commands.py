"""Every ``ros2 param set`` and ``--ros-args -p`` the README and docs show works on Jazzy.

``ros2 param set NODE NAME VALUE`` turns VALUE into a parameter value with
``rclpy.parameter.get_parameter_value`` (ros2/ros2cli, ros2param/ros2param/verb/set.py
imports it from rclpy since Iron; the function is ros2/rclpy rclpy/parameter.py, the
installed Jazzy wheel's here): ``yaml.safe_load`` of the text, then the type from the
YAML value (bool, int, float, lists of one of them, else string: the YAML value itself).
A YAML mapping (an unquoted JSON object) becomes a "string" holding a dict, and sending the
request fails in serialization (``TypeError: bad argument type for built-in operation``):
ros2cli ends with a traceback. Here each documented command is split as the shell splits
it, its value goes through that same function and is serialized as the SetParameters
request serializes it, and the node it names (built in-process) must accept the parameter
so typed, the commands of one node applied in the order the docs give them. Each
documented ``-p NAME:=VALUE`` goes through rcl itself (``rclpy.init`` with those
arguments) and every node of the graph that declares NAME must start with it.
"""
from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest
from rcl_interfaces.msg import Parameter as ParameterMsg
from rclpy.parameter import Parameter, get_parameter_value
from rclpy.serialization import serialize_message

from afv_interfaces import names
from afv_interfaces.testing import ros_context

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / 'README.md', ROOT / 'DEVELOPERS.md', *sorted((ROOT / 'docs').rglob('*.md'))]
# An inline code span (`...`) or a line of a code block that runs `ros2 param set`.
PARAM_SET = re.compile(r'`(ros2 param set [^`]+)`|^\s*(ros2 param set .+)$', re.MULTILINE)


def _documented_param_sets() -> list[tuple[str, str, str, str]]:
    """(file, node, parameter, value as the shell passes it) of every documented command."""
    found = []
    for path in DOCS:
        for match in PARAM_SET.finditer(path.read_text()):
            argv = shlex.split(match.group(1) or match.group(2))
            assert len(argv) == 6, f'{path.name}: {argv}: expected ros2 param set NODE NAME VALUE'
            found.append((path.name, *argv[3:]))
    return found


def _cli_value(text: str):
    """The ParameterValue ``ros2 param set`` sends for ``text`` (TypeError where it fails)."""
    value = get_parameter_value(string_value=text)
    serialize_message(value)            # what the service call does with it
    return value


def _node_classes() -> dict:
    from afv_dynamics.nodes.dynamics_node import DynamicsNode
    from afv_ride.nodes.recorder_node import RecorderNode
    from afv_seat_opt.nodes.seat_optimiser_node import SeatOptimiserNode
    from afv_terrain.nodes.terrain_node import TerrainNode
    return {f'/{names.NODE_SEAT_OPTIMISER}': SeatOptimiserNode,
            f'/{names.NODE_TERRAIN}': TerrainNode, f'/{names.NODE_DYNAMICS}': DynamicsNode,
            f'/{names.NODE_RECORDER}': RecorderNode}


def test_the_docs_show_the_request_json_command():
    commands = _documented_param_sets()
    assert any(name == 'request_json' for _, _, name, _ in commands), commands


@pytest.mark.parametrize('text, expected', [
    ('comfort', Parameter.Type.STRING), ('0.02', Parameter.Type.DOUBLE),
    ("'{\"method\": \"comfort\"}'", Parameter.Type.STRING),
    ("[1.0, 2.0]", Parameter.Type.DOUBLE_ARRAY),
])
def test_the_cli_typing_as_ros2cli_does(text, expected):
    """The oracle itself, on values whose type is known from ros2cli's documentation."""
    assert Parameter.Type(_cli_value(text).type) == expected


def test_an_unquoted_json_object_crashes_the_cli_typing():
    """What the README used to show: ros2cli's own function fails on it."""
    with pytest.raises(TypeError):
        _cli_value('{"method": "comfort", "travel_limit_m": 0.02}')


def test_every_documented_param_set_is_accepted_by_its_node(tmp_path):
    commands = _documented_param_sets()
    classes = _node_classes()
    by_node: dict[str, list] = {}
    for where, node, name, text in commands:
        assert node in classes, f'{where}: ros2 param set {node}: no such node of the graph'
        value = _cli_value(text)        # raises where ros2cli crashes
        by_node.setdefault(node, []).append((where, name, text, value))
    with ros_context() as ctx:
        for node_name, sets in by_node.items():
            overrides = ([Parameter('bag_path', value=str(tmp_path / 'bag'))]
                         if classes[node_name] is _node_classes()[f'/{names.NODE_RECORDER}']
                         else [])
            node = classes[node_name](context=ctx, parameter_overrides=overrides)
            try:
                for where, name, text, value in sets:
                    parameter = Parameter.from_parameter_msg(ParameterMsg(name=name, value=value))
                    [result] = node.set_parameters([parameter])
                    assert result.successful, (where, name, text, result.reason)
                    if name == 'request_json':      # a string holding the JSON object
                        assert parameter.type_ == Parameter.Type.STRING
                        assert parameter.value.startswith('{'), parameter.value
            finally:
                getattr(node, 'close', lambda: None)()
                node.destroy_node()


# --ros-args -p NAME:=VALUE: rcl reads VALUE as YAML itself (rcl_yaml_param_parser; a
# mapping, e.g. an unquoted JSON object, is refused: "Unknown YAML event"). In an inline
# code span with -p, or a command line of a code block.
RULE_SPANS = re.compile(r'`([^`]*-p [^`]*)`|^\s*((?:\.venv/bin/|ros2 )\S+ .*--ros-args .*)$',
                        re.MULTILINE)


def _documented_overrides() -> list[tuple[str, str]]:
    """(file, NAME:=VALUE as the shell passes it) of every documented ``-p``."""
    found = []
    for path in DOCS:
        for match in RULE_SPANS.finditer(path.read_text()):
            argv = shlex.split(match.group(1) or match.group(2))
            found += [(path.name, rule) for flag, rule in zip(argv, argv[1:], strict=False)
                      if flag == '-p' and ':=' in rule]
    return found


def _executables(tmp_path) -> dict:
    """Node classes of the graph's executables, built as ``--ros-args`` would build them."""
    from types import SimpleNamespace

    from afv_ride.nodes.live_view_node import LiveViewNode
    classes = _node_classes()
    # the live view without a server of its own (none is bound in this test)
    server = SimpleNamespace(host='127.0.0.1', url='ws://127.0.0.1:0')
    return {**{name.strip('/'): cls for name, cls in classes.items()},
            names.NODE_LIVE_VIEW: lambda **kw: LiveViewNode(server=server, **kw)}


def test_every_documented_ros_args_parameter_is_taken_by_the_nodes_that_declare_it(
        tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)          # a recorder writes its bag under bags/runs here
    import rclpy
    from rclpy.context import Context

    from afv_interfaces.testing import domain_id
    overrides = _documented_overrides()
    assert any(rule.startswith('run_metadata:=') for _, rule in overrides), overrides
    factories = _executables(tmp_path)
    declared = {}
    from afv_interfaces.runner import declare_start_parameters
    with ros_context() as ctx:
        for key, factory in factories.items():
            node = factory(context=ctx)
            declare_start_parameters(node, [], [])    # what run_node adds to every node
            declared[key] = {p.name for p in node.describe_parameters(
                node.list_parameters([], 0).names)}
            getattr(node, 'close', lambda: None)()
            node.destroy_node()
    for where, rule in overrides:
        name = rule.partition(':=')[0]
        takers = [key for key, params in declared.items() if name in params]
        assert takers, f'{where}: -p {rule}: no node of the graph declares {name!r}'
        for key in takers:
            ctx = Context()
            try:       # exactly what `<executable> --ros-args -p RULE` does, in-process
                rclpy.init(args=['--ros-args', '-p', rule], context=ctx, domain_id=domain_id())
            except Exception as exc:          # rclpy's RCLError: the rule does not parse
                pytest.fail(f'{where}: -p {rule}: rcl refuses it: {exc}')
            try:
                node = factories[key](context=ctx)
                declare_start_parameters(node, ['--ros-args', '-p', rule], None)
                getattr(node, 'close', lambda: None)()
                node.destroy_node()
            except Exception as exc:
                pytest.fail(f'{where}: -p {rule}: {key} refuses it: {exc}')
            finally:
                ctx.try_shutdown()
