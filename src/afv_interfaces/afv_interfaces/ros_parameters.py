"""ROS parameters generated from a settings class (:mod:`afv_interfaces.specs`).

:func:`declare` declares one parameter per setting with a descriptor (description with the
unit, type, range, choices, read-only) and returns the settings the node starts with;
:func:`check_update` is the body of a set-parameters callback (every change is checked with
the whole settings, so cross-field checks hold too); :func:`current` reads them back;
:func:`to_parameters` turns settings values into typed parameters (for a pre-set callback).
Every function takes a ``prefix`` (``'comfort.'``): the settings then live under
``comfort.travel_limit_m`` and so on, as nested keys of a parameter file.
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


def descriptor(f: Field, prefix: str = '') -> ParameterDescriptor:
    """The descriptor ``ros2 param describe`` shows for setting ``f``."""
    d = ParameterDescriptor(name=prefix + f.name, type=_TYPES[(f.kind, f.sequence)],
                            description=help_text(f), read_only=f.spec.read_only)
    s = f.spec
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


def to_parameter_value(f: Field, value: Any) -> Any:
    """A settings value as the ROS parameter holds it.

    None travels as NaN; a tuple stays the same object (rclpy takes it as an array), so that
    a declared default is the spec's own object.
    """
    if f.optional and value is None:
        return math.nan
    return value


def to_parameters(cls: type[Settings], values: Mapping[str, Any],
                  prefix: str = '') -> list[Parameter]:
    """Typed parameters for the settings ``values`` (names without ``prefix``).

    Each has the type of its declaration (an empty list too); the values are not checked.
    """
    names = {f.name: f for f in fields(cls)}
    out = []
    for name, value in values.items():
        f = names[name]
        out.append(Parameter(prefix + name, _PARAMETER_TYPES[_TYPES[(f.kind, f.sequence)]],
                             to_parameter_value(f, value)))
    return out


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
        default = to_parameter_value(f, f.default)
        if f.sequence and not default:
            declare_empty_array(node, name, d)
        else:
            node.declare_parameter(name, default, d)
    return current(node, cls, skip=skipped, prefix=prefix)


def current(node: Node, cls: type[S], skip: Iterable[str] = (), prefix: str = '') -> S:
    """The settings in force on ``node``."""
    skipped = set(skip)
    values = {f.name: _from_parameter(f, node.get_parameter(prefix + f.name).value)
              for f in fields(cls) if f.name not in skipped}
    return cls(**values)


def _from_parameter(f: Field, value: Any) -> Any:
    if f.sequence and value is not None:
        return tuple(value)
    return value


def check_update(node: Node, cls: type[Settings], parameters: Sequence[Parameter],
                 skip: Iterable[str] = (), prefix: str = '') -> SetParametersResult:
    """Would ``parameters`` leave valid settings? (the body of a set-parameters callback).

    With a ``prefix`` only the parameters under it are the settings', and the reason of a
    refusal names the parameter in full (``comfort.travel_limit_m: expected ...``).
    """
    names = {f.name: f for f in fields(cls)}
    skipped = set(skip)
    values = {name: _from_parameter(f, node.get_parameter(prefix + name).value)
              for name, f in names.items()
              if name not in skipped and node.has_parameter(prefix + name)}
    for p in parameters:
        name = p.name[len(prefix):] if p.name.startswith(prefix) else None
        if name in names and name not in skipped:
            values[name] = _from_parameter(names[name], p.value)
    try:
        cls(**values)
    except SpecError as exc:
        return SetParametersResult(successful=False, reason=prefix + str(exc))
    return SetParametersResult(successful=True)
