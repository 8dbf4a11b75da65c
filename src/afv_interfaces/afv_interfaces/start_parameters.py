"""Start parameters a node was given but does not take: typos, other nodes' keys, wrong types.

rclpy gives a node the ``-p NAME:=VALUE`` rules of its command line and, of each
``--params-file``, the ``/**`` section and the section of its full name (``/terrain``,
``/vehicle_1/terrain``), and silently ignores every key the node does not declare: a typo
(``speed_kmhh``) runs a whole run with the default. This module finds them, without rclpy:
it reads the ``--ros-args`` of the command line and the files itself, and compares each
key with what the node declares and with :data:`afv_interfaces.parameter_table.PARAMETERS`
(every node of the graph, checked against the nodes' declarations by a test).

What is a finding (:func:`findings`):

* a key of a section for this node (its full name, or ``-p``) that it does not declare;
* a key of a ``/**`` section (shared by every node) that no node of the graph declares, or
  whose value has the wrong type for a node of the graph that declares it (a key of another
  node with the right type is fine);
* a section no node of the graph can take (``/dynamcs``, a wildcard other than ``/**``,
  which rclpy does not apply), and a ``-p NODE:NAME:=VALUE`` rule for another node.

Each is a warning naming the key, where it was given and the nearest known name ("did you
mean"); with ``strict_parameters`` set (:class:`StartParameterSettings`) they are an error:
the node does not start (one line, exit 2). The runner applies this to every node
(:func:`afv_interfaces.runner.run_node`).
"""
from __future__ import annotations

import difflib
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from afv_interfaces.errors import InputError
from afv_interfaces.specs import Settings, setting

#: The section of a parameter file for every node.
EVERY_NODE = '/**'
#: rcl_interfaces/ParameterType values by name, as the table spells them; 'any': a
#: dynamically typed parameter (every type accepted by rclpy, checked by the node).
TYPE_NAMES = {1: 'bool', 2: 'integer', 3: 'double', 4: 'string', 5: 'byte_array',
              6: 'bool_array', 7: 'integer_array', 8: 'double_array', 9: 'string_array'}
ANY = 'any'
#: ROS arguments that take a value, besides -p/--param and --params-file.
_WITH_VALUE = frozenset({'-r', '--remap', '-e', '--enclave', '--log-level',
                         '--log-config-file', '--log-file-name'})


@dataclass(frozen=True)
class StartParameterSettings(Settings):
    """What the runner declares on every node."""

    strict_parameters: bool = setting(
        False, 'refuse to start (one line, exit 2) on a start parameter that this node does '
        'not take: no parameter of it (or, in a /** section, of any node of the graph), or of '
        'the wrong type for the node it belongs to; otherwise each is a warning',
        read_only=True)


class StartParameterError(InputError):
    """Start parameters refused under ``strict_parameters`` (the message names them all)."""


@dataclass(frozen=True)
class Given:
    """One start parameter as the command line or a file gives it."""

    name: str
    type: str | None     # a TYPE_NAMES value; None: an empty list (any array)
    origin: str          # '-p', or the parameter file
    section: str         # '/**', a node's full name; '' for -p

    def where(self) -> str:
        return f'-p {self.name}' if self.origin == '-p' else f'{self.origin}: {self.section}'


def value_type(value: Any) -> str | None:
    """The parameter type rcl gives a YAML value (None: an empty list, of no type)."""
    if isinstance(value, bool):
        return 'bool'
    if isinstance(value, int):
        return 'integer'
    if isinstance(value, float):
        return 'double'
    if isinstance(value, list):
        if not value:
            return None
        for kind, name in ((bool, 'bool_array'), (int, 'integer_array'),
                           (float, 'double_array'), (str, 'string_array')):
            if all(isinstance(v, kind) and (kind is bool or not isinstance(v, bool))
                   for v in value):
                return name
    return 'string'              # a text; also YAML's null, which rcl reads as 'null'


def compatible(given: str | None, declared: str) -> bool:
    """Would a node that declares ``declared`` take a value of type ``given``?"""
    if declared == ANY:
        return True
    if given is None:
        return declared.endswith('_array')
    return given == declared


def ros_arguments(argv: Sequence[str]) -> Iterator[tuple[str, str]]:
    """``('param', 'NAME:=VALUE')`` and ``('file', PATH)`` of the ``--ros-args`` sections."""
    inside = False
    words = iter(argv)
    for word in words:
        if word == '--ros-args':
            inside = True
        elif word == '--':
            inside = False
        elif not inside:
            continue
        elif word in ('-p', '--param'):
            yield 'param', next(words, '')
        elif word == '--params-file':
            yield 'file', next(words, '')
        elif word in _WITH_VALUE:
            next(words, None)


def _flatten(tree: Mapping, prefix: str = '') -> Iterator[tuple[str, Any]]:
    for key, value in tree.items():
        if isinstance(value, Mapping):
            yield from _flatten(value, f'{prefix}{key}.')
        else:
            yield f'{prefix}{key}', value


def _yaml_value(text: str) -> Any:
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError:
        return text


def given_parameters(argv: Sequence[str], full_name: str, graph_nodes: Iterable[str]
                     ) -> tuple[list[Given], list[str]]:
    """The start parameters of the node ``full_name`` (``/ns/name``) from ``argv``, and the
    findings about sections and rules no node of the graph takes.
    """
    name = full_name.rsplit('/', 1)[-1]
    nodes = sorted(set(graph_nodes))
    given: list[Given] = []
    notes: list[str] = []
    for kind, text in ros_arguments(argv):
        if kind == 'param':
            target, _, value = text.partition(':=')
            node, _, key = target.rpartition(':')
            if node and node not in (name, full_name):
                notes.append(f'-p {target}: addressed to node {node!r}, not to this node '
                             f'({full_name})')
                continue
            given.append(Given(key, value_type(_yaml_value(value)), '-p', ''))
            continue
        try:
            tree = yaml.safe_load(Path(text).read_text())
        except (OSError, yaml.YAMLError):
            continue                # rcl read it; what it refuses, it refuses at init
        if not isinstance(tree, Mapping):
            continue
        for key, body in tree.items():
            section = str(key) if str(key).startswith('/') else f'/{key}'
            parameters = body.get('ros__parameters') if isinstance(body, Mapping) else None
            if not isinstance(parameters, Mapping):
                continue
            if section in (EVERY_NODE, full_name):
                given.extend(Given(k, value_type(v), text, section)
                             for k, v in _flatten(parameters))
            elif '*' in section:
                notes.append(f'{text}: {section}: rclpy applies no wildcard section but '
                             f"'{EVERY_NODE}' (and full node names): no node takes it")
            elif section.rsplit('/', 1)[-1] not in nodes:
                close = difflib.get_close_matches(section.rsplit('/', 1)[-1], nodes, n=1)
                hint = f" (did you mean '{section.rsplit('/', 1)[0]}/{close[0]}'?)" if close \
                    else ''
                notes.append(f'{text}: {section}: names no node of the graph{hint} '
                             f'(nodes: {", ".join(nodes)})')
    return given, notes


def _hint(key: str, candidates: Iterable[str]) -> str:
    close = difflib.get_close_matches(key, sorted(set(candidates)), n=1)
    return f" (did you mean '{close[0]}'?)" if close else ''


def findings(given: Iterable[Given], own: Mapping[str, str],
             graph: Mapping[str, Mapping[str, str]], node: str) -> list[str]:
    """What ``node`` (declaring ``own``: name -> type) does not take of ``given``.

    ``graph``: every node's parameters (node -> name -> type). A key the node declares is
    rclpy's business (it refuses a wrong type at declaration).
    """
    everywhere = {name for types in graph.values() for name in types} | set(own)
    out: list[str] = []
    for g in given:
        if g.name in own:
            continue
        owners = {other: types[g.name] for other, types in sorted(graph.items())
                  if other != node and g.name in types}
        if g.section == EVERY_NODE:
            if not owners:
                text = (f"'{g.name}' is no parameter of any node of the graph"
                        f'{_hint(g.name, everywhere)}')
            else:
                wrong = [f'{other} takes {kind}' for other, kind in owners.items()
                         if not compatible(g.type, kind)]
                if not wrong:
                    continue        # another node's key, of its type: for that node
                text = (f"'{g.name}' is {g.type or 'an empty list'}, but "
                        f'{", ".join(wrong)}')
        else:
            text = f"'{g.name}' is no parameter of {node}"
            text += (f' (it is one of {", ".join(owners)})' if owners
                     else _hint(g.name, own) or _hint(g.name, everywhere))
        line = f'{g.where()}: {text}'
        if line not in out:
            out.append(line)
    return out
