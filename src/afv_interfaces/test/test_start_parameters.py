"""The matching of start parameters against a node and the graph (no rclpy).

The oracle is the rule as the issue states it, on a small invented graph: a key of this
node is fine; a typo is named with the nearest name; another node's key is fine in ``/**``
unless of the wrong type for it; a key of no node is named with the nearest of all names.
"""
from __future__ import annotations

import sys

import pytest

from afv_interfaces.start_parameters import (
    EVERY_NODE,
    Given,
    compatible,
    findings,
    given_parameters,
    ros_arguments,
    value_type,
)

GRAPH = {'terrain': {'speed_kmh': 'double', 'profile': 'string', 'use_sim_time': 'bool'},
         'dynamics': {'seat_x_m': 'any', 'gap_factor': 'double', 'use_sim_time': 'bool'},
         'recorder': {'topics': 'string_array', 'use_sim_time': 'bool'}}
TERRAIN = GRAPH['terrain']


def shared(name, kind):
    return Given(name, kind, 'f.yaml', EVERY_NODE)


def mine(name, kind):
    return Given(name, kind, 'f.yaml', '/terrain')


def test_no_rclpy_needed():
    import subprocess
    code = ('import sys, afv_interfaces.start_parameters, afv_interfaces.parameter_table; '
            "sys.exit('rclpy' in sys.modules)")
    assert subprocess.run([sys.executable, '-c', code], timeout=60).returncode == 0


@pytest.mark.parametrize('given', [
    shared('speed_kmh', 'double'), mine('profile', 'string'), Given('use_sim_time', 'bool',
                                                                     '-p', ''),
    shared('gap_factor', 'double'),          # the dynamics node's, of its type
    shared('seat_x_m', 'string'),            # dynamically typed: the dynamics node checks it
    shared('topics', None),                  # an empty list fits any array
])
def test_what_is_fine(given):
    assert findings([given], TERRAIN, GRAPH, 'terrain') == []


def test_a_typo_for_this_node_names_the_nearest_own_name():
    [line] = findings([mine('speed_kmhh', 'double')], TERRAIN, GRAPH, 'terrain')
    assert line == ("f.yaml: /terrain: 'speed_kmhh' is no parameter of terrain "
                    "(did you mean 'speed_kmh'?)")


def test_another_nodes_key_given_to_this_node_names_that_node():
    [line] = findings([Given('gap_factor', 'double', '-p', '')], TERRAIN, GRAPH, 'terrain')
    assert line == "-p gap_factor: 'gap_factor' is no parameter of terrain (it is one of dynamics)"


def test_a_shared_key_of_no_node_names_the_nearest_of_all():
    [line] = findings([shared('gap_factr', 'double')], TERRAIN, GRAPH, 'terrain')
    assert line == ("f.yaml: /**: 'gap_factr' is no parameter of any node of the graph "
                    "(did you mean 'gap_factor'?)")
    [line] = findings([shared('no_such_key', 'integer')], TERRAIN, GRAPH, 'terrain')
    assert line == "f.yaml: /**: 'no_such_key' is no parameter of any node of the graph"


def test_a_shared_key_of_the_wrong_type_for_its_node():
    [line] = findings([shared('gap_factor', 'string')], TERRAIN, GRAPH, 'terrain')
    assert line == "f.yaml: /**: 'gap_factor' is string, but dynamics takes double"
    [line] = findings([shared('topics', 'string')], TERRAIN, GRAPH, 'terrain')
    assert 'recorder takes string_array' in line


def test_each_finding_once():
    twice = [mine('speed_kmhh', 'double')] * 2
    assert len(findings(twice, TERRAIN, GRAPH, 'terrain')) == 1


@pytest.mark.parametrize('value, kind', [
    (True, 'bool'), (3, 'integer'), (3.0, 'double'), ('x', 'string'), (None, 'string'),
    ([1, 2], 'integer_array'), ([1.0], 'double_array'), (['a'], 'string_array'),
    ([True], 'bool_array'), ([], None),
])
def test_value_types_are_rcls(value, kind):
    assert value_type(value) == kind


def test_integers_are_no_doubles_as_for_rclpy():
    assert not compatible('integer', 'double') and compatible('double', 'double')
    assert compatible('integer', 'any') and compatible(None, 'double_array')
    assert not compatible(None, 'double')


def test_the_ros_arguments_are_read_from_every_section():
    argv = ['prog', '--own', '--ros-args', '-r', '__ns:=/v1', '-p', 'a:=1', '--params-file',
            'f.yaml', '--', 'x', '-p', 'not:=ros', '--ros-args', '--param', 'b:=2',
            '--log-level', 'debug']
    assert list(ros_arguments(argv)) == [('param', 'a:=1'), ('file', 'f.yaml'),
                                         ('param', 'b:=2')]


def test_files_sections_and_rules(tmp_path):
    path = tmp_path / 'p.yaml'
    path.write_text('/**:\n  ros__parameters:\n    no_such_key: 1\n    nested: {deep: [1.5]}\n'
                    'terrain:\n  ros__parameters:\n    speed_kmhh: 40.0\n'
                    '/v2/terrain:\n  ros__parameters:\n    speed_kmh: "fast"\n'
                    '/dynamcs:\n  ros__parameters:\n    gap_factor: 2.0\n'
                    '/*/terrain:\n  ros__parameters:\n    speed_kmh: 1.0\n')
    argv = ['terrain_node', '--ros-args', '--params-file', str(path), '-p', 'profile:=csv',
            '-p', 'dynamics:gap_factor:=2.0', '-p', 'terrain:speed_kmh:=4.0']
    given, notes = given_parameters(argv, '/terrain', GRAPH)
    assert given == [Given('no_such_key', 'integer', str(path), EVERY_NODE),
                     Given('nested.deep', 'double_array', str(path), EVERY_NODE),
                     Given('speed_kmhh', 'double', str(path), '/terrain'),
                     Given('profile', 'string', '-p', ''),
                     Given('speed_kmh', 'double', '-p', '')]
    # /v2/terrain is another vehicle's terrain: not this one's business
    assert len(notes) == 3, notes
    assert "/dynamcs: names no node of the graph (did you mean '/dynamics'?)" in notes[0]
    assert '/*/terrain: rclpy applies no wildcard section' in notes[1]
    assert notes[2].startswith("-p dynamics:gap_factor: addressed to node 'dynamics'")


def test_a_namespaced_node_takes_its_full_name_section(tmp_path):
    path = tmp_path / 'p.yaml'
    path.write_text('/v1/terrain:\n  ros__parameters:\n    speed_kmhh: 1.0\n'
                    '/terrain:\n  ros__parameters:\n    speed_kmhh: 2.0\n')
    given, notes = given_parameters(['t', '--ros-args', '--params-file', str(path)],
                                    '/v1/terrain', GRAPH)
    assert given == [Given('speed_kmhh', 'double', str(path), '/v1/terrain')] and not notes
