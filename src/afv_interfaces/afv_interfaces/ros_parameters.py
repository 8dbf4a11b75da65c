"""ROS parameters generated from a settings class (:mod:`afv_interfaces.specs`).

:func:`declare` declares one parameter per setting with a descriptor (description with the
unit, type, range, choices, read-only) and returns the settings the node starts with;
:func:`check_update` is the body of a set-parameters callback (every change is checked with
the whole settings, so cross-field checks hold too); :func:`current` reads them back;
:func:`to_parameters` turns settings values into typed parameters (for a pre-set callback).
Every function takes a ``prefix`` (``'comfort.'``): the settings then live under
``comfort.travel_limit_m`` and so on, as nested keys of a parameter file.

An optional setting (``float | None``: None is "not given", e.g. the preset's value) is a
parameter declared without a value (NOT_SET; ``ros2 param get`` says "Parameter not set").
It is dynamically typed in rclpy's terms, because rclpy answers a GetParameters request
that names a statically typed unset parameter with no values at all (``ros2 param dump``
would show nothing); its type is checked here instead (a number; NaN is refused). YAML's
``null``, which rcl reads as the text 'null' (a dump of an unset parameter writes it), is
"not given" too. Once given it cannot be unset again in a running node: rclpy would delete
a parameter set to no value, so that is refused.
"""
from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any, TypeVar

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    ParameterType,
    SetParametersResult,
)
from rclpy.exceptions import ParameterUninitializedException
from rclpy.node import Node
from rclpy.parameter import Parameter

from afv_interfaces.specs import Field, Settings, SpecError, fields, help_text
from afv_interfaces.start_parameters import ANY, TYPE_NAMES

S = TypeVar('S', bound=Settings)

_TYPES = {(float, False): ParameterType.PARAMETER_DOUBLE,
          (int, False): ParameterType.PARAMETER_INTEGER,
          (bool, False): ParameterType.PARAMETER_BOOL,
          (str, False): ParameterType.PARAMETER_STRING,
          (float, True): ParameterType.PARAMETER_DOUBLE_ARRAY,
          (int, True): ParameterType.PARAMETER_INTEGER_ARRAY,
          (str, True): ParameterType.PARAMETER_STRING_ARRAY}
_PARAMETER_TYPES = {ParameterType.PARAMETER_DOUBLE: Parameter.Type.DOUBLE,
                    ParameterType.PARAMETER_INTEGER: Parameter.Type.INTEGER,
                    ParameterType.PARAMETER_BOOL: Parameter.Type.BOOL,
                    ParameterType.PARAMETER_STRING: Parameter.Type.STRING,
                    ParameterType.PARAMETER_DOUBLE_ARRAY: Parameter.Type.DOUBLE_ARRAY,
                    ParameterType.PARAMETER_INTEGER_ARRAY: Parameter.Type.INTEGER_ARRAY,
                    ParameterType.PARAMETER_STRING_ARRAY: Parameter.Type.STRING_ARRAY}


#: YAML's null as rcl reads it in a parameter file or a ``-p`` value: a text.
YAML_NULLS = frozenset({'null', 'Null', 'NULL', '~'})


def descriptor(f: Field, prefix: str = '') -> ParameterDescriptor:
    """The descriptor ``ros2 param describe`` shows for setting ``f``."""
    d = ParameterDescriptor(name=prefix + f.name, type=_TYPES[(f.kind, f.sequence)],
                            description=help_text(f), read_only=f.spec.read_only)
    s = f.spec
    if f.optional:
        # declared without a value: rclpy would answer GetParameters with nothing for a
        # statically typed unset parameter; the type is checked with the settings
        d.type = ParameterType.PARAMETER_NOT_SET
        d.dynamic_typing = True
        d.additional_constraints = f'{f.expectation()} (not set: none)'
    if s.choices is not None:
        d.additional_constraints = 'one of: ' + ', '.join(str(c) for c in s.choices)
    if f.kind in (int, float) and not f.sequence and not f.optional:
        low = s.minimum if s.minimum is not None else None
        if s.above is not None:
            # rclpy ranges are inclusive: the next number above is the closest to '>'.
            low = math.nextafter(s.above, math.inf) if f.kind is float else int(s.above) + 1
        high = s.maximum
        if low is not None or high is not None:
            if f.kind is float:
                d.floating_point_range = [FloatingPointRange(
                    from_value=-math.inf if low is None else float(low),
                    to_value=math.inf if high is None else float(high), step=0.0)]
            else:
                d.integer_range = [IntegerRange(
                    from_value=-2 ** 63 if low is None else int(math.ceil(low)),
                    to_value=2 ** 63 - 1 if high is None else int(high), step=0)]
    return d


def to_parameters(cls: type[Settings], values: Mapping[str, Any],
                  prefix: str = '') -> list[Parameter]:
    """Typed parameters for the settings ``values`` (names without ``prefix``).

    Each has the type of its declaration (an empty list too); the values are not checked.
    An optional setting's None is left out: its parameter then stays unset (a parameter set
    to no value would be deleted by rclpy).
    """
    names = {f.name: f for f in fields(cls)}
    out = []
    for name, value in values.items():
        f = names[name]
        if f.optional and value is None:
            continue
        out.append(Parameter(prefix + name, _PARAMETER_TYPES[_TYPES[(f.kind, f.sequence)]],
                             value))
    return out


def declared_types(node: Node) -> dict[str, str]:
    """Every parameter ``node`` declares, with its type as the parameter table spells it
    (:data:`afv_interfaces.start_parameters.TYPE_NAMES`; 'any': dynamically typed).
    """
    names = sorted(node.list_parameters([], 0).names)      # depth 0: every name
    return {name: ANY if d.dynamic_typing else TYPE_NAMES.get(d.type, str(d.type))
            for name, d in zip(names, node.describe_parameters(names), strict=True)}


def declare_empty_array(node: Node, name: str, descriptor: ParameterDescriptor) -> None:
    """Declare array parameter ``name`` (type from ``descriptor``) with the default ``[]``.

    An empty list has no type of its own (rclpy would take it for a byte array): declare the
    array type, then give it its empty value unless one was passed at start, so that
    GetParameters (``ros2 param get/dump``) always has a value to show.
    """
    array = _PARAMETER_TYPES[descriptor.type]
    node.declare_parameter(name, array, descriptor)
    try:
        node.get_parameter(name)
    except ParameterUninitializedException:
        node.set_parameters([Parameter(name, array, [])])


def declare(node: Node, cls: type[S], skip: Iterable[str] = (), prefix: str = '') -> S:
    """Declare every setting of ``cls`` on ``node``; the settings the node starts with.

    Values given at start (``-p``, a parameter file, ``parameter_overrides``) are checked as a
    whole: a bad one raises :class:`SpecError` naming it (the runner prints it in one line).
    """
    skipped = set(skip)
    for f in fields(cls):
        if f.name in skipped:
            continue
        name = prefix + f.name
        d = descriptor(f, prefix)
        if f.optional and f.default is not None:
            raise TypeError(f'{cls.__name__}.{f.name}: an optional setting defaults to None')
        if f.sequence and not f.default:
            declare_empty_array(node, name, d)
        else:
            node.declare_parameter(name, f.default, d)   # None: declared without a value
    return current(node, cls, skip=skipped, prefix=prefix)


def current(node: Node, cls: type[S], skip: Iterable[str] = (), prefix: str = '') -> S:
    """The settings in force on ``node``."""
    skipped = set(skip)
    values = {f.name: _from_parameter(f, node.get_parameter(prefix + f.name).value)
              for f in fields(cls) if f.name not in skipped}
    return cls(**values)


def settings_from_values(cls: type[S], values: Mapping[str, Any]) -> S:
    """``cls`` from parameter values by setting name (a NOT_SET or null optional: None)."""
    names = {f.name: f for f in fields(cls)}
    return cls(**{name: _from_parameter(names[name], value) for name, value in values.items()})


def _from_parameter(f: Field, value: Any) -> Any:
    if f.sequence and value is not None:
        return tuple(value)
    if f.optional and isinstance(value, str) and value in YAML_NULLS:
        return None
    return value


def unset_refusal(node: Node, parameters: Sequence[Parameter]) -> SetParametersResult | None:
    """The refusal of a set that would leave a declared parameter without a value (rclpy
    deletes a parameter set to NOT_SET), or None. Declarations (not yet declared) pass.
    """
    for p in parameters:
        if p.type_ == Parameter.Type.NOT_SET and node.has_parameter(p.name):
            return SetParametersResult(successful=False, reason=(
                f'{p.name}: cannot be unset in a running node; start the node without '
                f'{p.name} to leave it unset'))
    return None


def check_update(node: Node, cls: type[Settings], parameters: Sequence[Parameter],
                 skip: Iterable[str] = (), prefix: str = '') -> SetParametersResult:
    """Would ``parameters`` leave valid settings? (the body of a set-parameters callback).

    With a ``prefix`` only the parameters under it are the settings', and the reason of a
    refusal names the parameter in full (``comfort.travel_limit_m: expected ...``).
    """
    refusal = unset_refusal(node, parameters)
    if refusal is not None:
        return refusal
    names = {f.name: f for f in fields(cls)}
    skipped = set(skip)
    values = {}
    for name, f in names.items():
        if name not in skipped and node.has_parameter(prefix + name):
            try:
                values[name] = _from_parameter(f, node.get_parameter(prefix + name).value)
            except ParameterUninitializedException:
                pass    # declared, its value still to come (declare_empty_array)
    for p in parameters:
        if p.type_ == Parameter.Type.NOT_SET:
            continue    # a declaration without a value yet (e.g. an array before its [])
        name = p.name[len(prefix):] if p.name.startswith(prefix) else None
        if name in names and name not in skipped:
            values[name] = _from_parameter(names[name], p.value)
    try:
        cls(**values)
    except SpecError as exc:
        return SetParametersResult(successful=False, reason=prefix + str(exc))
    return SetParametersResult(successful=True)
