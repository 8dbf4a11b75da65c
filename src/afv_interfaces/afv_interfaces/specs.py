"""Typed settings: one source for every default, unit, range and check (no rclpy).

A settings class is a frozen dataclass whose fields are made with :func:`setting`::

    @dataclass(frozen=True)
    class SeatRequest(Settings):
        seat_stiffness: float = setting(20000.0, 'seat suspension stiffness Kp', unit='N/m',
                                        above=0.0)
        method: str = setting('comfort', 'what to optimise', choices=('comfort', 'ga'))

Building an instance checks every field (:class:`SpecError` names the field, the value and
what was expected); :meth:`Settings.check_together` adds checks across fields. From the
same class come the command-line options (:func:`add_options`, :func:`from_options`), the
JSON schema (:func:`json_schema`), a mapping with unknown keys refused (:func:`from_mapping`)
and, in :mod:`afv_interfaces.ros_parameters`, the ROS parameter declarations.

Supported field types: ``float``, ``int``, ``bool``, ``str``, ``tuple[float, ...]``,
``tuple[int, ...]``, ``tuple[str, ...]`` and ``float | None`` (None: not given, e.g. "the
preset's value"; a command-line option left out, a ROS parameter declared without a value).
NaN is refused like infinity, in every numeric setting, optional or not.
"""
from __future__ import annotations

import argparse
import dataclasses
import difflib
import math
import numbers
import types
import typing
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, TypeVar

from afv_interfaces.errors import InputError

SPEC_KEY = 'afv_spec'
S = TypeVar('S', bound='Settings')


class SpecError(InputError):
    """A setting outside what its spec allows (the message names field, value, expectation)."""


@dataclass(frozen=True)
class Spec:
    """What a setting means and allows; read by every generator."""

    description: str
    unit: str = ''                       # SI unit symbol; '' when dimensionless
    minimum: float | None = None         # value >= minimum
    above: float | None = None           # value > above
    maximum: float | None = None         # value <= maximum
    choices: tuple[Any, ...] | None = None
    length: int | None = None            # exact length of a tuple setting
    read_only: bool = False              # ROS: set at start only
    min_length: int | None = None        # least length of a tuple setting
    unique: bool = False                 # a tuple setting's items are all different
    quantity: str = ''                   # what :meth:`Field.rule` calls it ('' : from the name)

    def admits(self, value: Any) -> bool:
        """Whether a value of the setting's kind is one of the choices and in range."""
        if self.choices is not None and value not in self.choices:
            return False
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return True
        return not ((self.minimum is not None and value < self.minimum)
                    or (self.above is not None and value <= self.above)
                    or (self.maximum is not None and value > self.maximum))


def setting(default: Any, description: str, *, unit: str = '', minimum: float | None = None,
            above: float | None = None, maximum: float | None = None,
            choices: Iterable[Any] | None = None, length: int | None = None,
            read_only: bool = False, min_length: int | None = None,
            unique: bool = False) -> Any:
    """A dataclass field with its :class:`Spec` (lists are stored as tuples)."""
    if isinstance(default, list):
        default = tuple(default)
    spec = Spec(description, unit, minimum, above, maximum,
                None if choices is None else tuple(choices), length, read_only, min_length,
                unique)
    return dataclasses.field(default=default, metadata={SPEC_KEY: spec})


def same_setting(cls: type[Settings], name: str) -> Any:
    """A field of another settings class with ``cls.name``'s own default and spec (one
    source: a change there is a change here).
    """
    f = field(cls, name)
    return dataclasses.field(default=f.default, metadata={SPEC_KEY: f.spec})


@dataclass(frozen=True)
class Field:
    """One setting as the generators see it."""

    name: str
    kind: type                 # float, int, bool, str
    sequence: bool             # a tuple of ``kind``
    optional: bool             # float | None
    default: Any
    spec: Spec

    @property
    def option(self) -> str:
        return '--' + self.name.replace('_', '-')

    def expectation(self) -> str:
        """'a number > 0 (N/m)' and the like, for messages and help."""
        s = self.spec
        if s.choices is not None:
            text = 'one of ' + ', '.join(str(c) for c in s.choices)
        elif self.kind is bool:
            text = 'true or false'
        elif self.kind is str:
            text = 'a text'
        else:
            noun = 'an integer' if self.kind is int else 'a number'
            bounds = []
            if s.above is not None:
                bounds.append(f'> {s.above:g}')
            if s.minimum is not None:
                bounds.append(f'>= {s.minimum:g}')
            if s.maximum is not None:
                bounds.append(f'<= {s.maximum:g}')
            text = noun + (' ' + ' and '.join(bounds) if bounds else '')
        if self.sequence:
            count = (f'{s.length} ' if s.length else
                     f'at least {s.min_length} ' if s.min_length else '')
            distinct = 'different ' if s.unique else ''
            text = f'a list of {count}{distinct}values, each {text}'
        if s.unit:
            text += f' ({s.unit})'
        if self.optional:
            text += ', or none'
        return text

    def rule(self) -> str:
        """The range of a numeric setting as a user reads it: '0 < speed <= 150 km/h'."""
        s = self.spec
        text = s.quantity or _quantity_of(self.name)
        if s.above is not None or s.minimum is not None:
            low, sign = (s.above, '<') if s.above is not None else (s.minimum, '<=')
            text = f'{_number_text(low)} {sign} {text}'
        if s.maximum is not None:
            text += f' <= {_number_text(s.maximum)}'
        return text + (f' {s.unit}' if s.unit else '')

    def check_number(self, value: Any, label: str, why: str = '',
                     error: type[Exception] = SpecError) -> float | int:
        """``value`` (an int or a finite float, numpy's too) within the range, else ``error``
        (default :class:`SpecError`: ``'{label}: expected {rule}{why}, got {value}'``).
        """
        integer = self.kind is int
        if isinstance(value, bool) or not isinstance(
                value, numbers.Integral if integer else numbers.Real):
            what = 'an integer' if integer else 'a number'
            raise error(f'{label}: expected {what}, {self.rule()}{why}, got {value!r}')
        number = int(value) if integer else float(value)
        if not (math.isfinite(number) and self.spec.admits(number)):
            raise error(f'{label}: expected {self.rule()}{why}, got {_number_text(value)}')
        return number

    def check(self, value: Any, source: str = '') -> Any:
        """``value`` converted to the field's type, or :class:`SpecError`."""
        where = f'{source}: ' if source else ''
        if self.optional and value is None:
            return None
        if self.sequence:
            if isinstance(value, (str, bytes)) or not isinstance(value, Iterable):
                raise SpecError(f'{where}{self.name}: expected {self.expectation()}, '
                                f'got {value!r}')
            items = tuple(value)
            s = self.spec
            if ((s.length is not None and len(items) != s.length)
                    or (s.min_length is not None and len(items) < s.min_length)):
                raise SpecError(f'{where}{self.name}: expected {self.expectation()}, got '
                                f'{len(items)} value(s) {list(items)!r}')
            if s.unique and len(set(items)) != len(items):
                raise SpecError(f'{where}{self.name}: expected {self.expectation()}, got '
                                f'repeated values {list(items)!r}')
            checked = tuple(self._scalar(item, value, where) for item in items)
            # A tuple already in its checked form is kept as is, so that a default stays the
            # spec's own object wherever it travels (CLI, ROS parameter, settings instance).
            if isinstance(value, tuple) and all(
                    a is b for a, b in zip(checked, value, strict=True)):
                return value
            return checked
        return self._scalar(value, value, where)

    def _scalar(self, value: Any, shown: Any, where: str) -> Any:
        value = _coerced(self.kind, value)
        if value is _REFUSED or not self.spec.admits(value):
            raise SpecError(f'{where}{self.name}: expected {self.expectation()}, got {shown!r}')
        return value


def _quantity_of(name: str) -> str:
    """'sample rate' of 'sample_rate_hz': a setting's name without its unit suffix."""
    for suffix in ('_kmh', '_hz', '_m', '_s'):
        name = name.removesuffix(suffix)
    return name.replace('_', ' ')


def _number_text(value: Any) -> str:
    """``value`` as a user reads it: 1e+06, nan, 3, or the repr of what is not a number."""
    if isinstance(value, numbers.Integral) and not isinstance(value, bool):
        return str(int(value))
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        return f'{float(value):g}'
    return repr(value)


def quantity(name: str, description: str, *, kind: type = float, unit: str = '',
             minimum: float | None = None, above: float | None = None,
             maximum: float | None = None, label: str = '') -> Field:
    """A numeric range outside a settings class (a module constant), checked with
    :meth:`Field.check_number`; ``label`` is what :meth:`Field.rule` calls it.
    """
    return Field(name, kind, False, False, None,
                 Spec(description, unit, minimum, above, maximum, quantity=label))


def narrowed(f: Field, **bounds: float | None) -> Field:
    """``f`` with some of its bounds (``minimum``, ``above``, ``maximum``) replaced."""
    return dataclasses.replace(f, spec=dataclasses.replace(f.spec, **bounds))


#: What :func:`_coerced` returns for a value not of the setting's kind.
_REFUSED = object()


def _coerced(kind: type, value: Any) -> Any:
    """``value`` as a ``kind`` (an integral float is an int; a bool is no number; NaN and
    infinities are no float), or :data:`_REFUSED`.
    """
    if kind in (bool, str):
        return value if isinstance(value, kind) else _REFUSED
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return _REFUSED
    if kind is int:
        return int(value) if isinstance(value, int) or value.is_integer() else _REFUSED
    return float(value) if math.isfinite(value) else _REFUSED


def _kind(annotation: Any) -> tuple[type, bool, bool]:
    """(scalar type, is a tuple, is optional) of a field annotation."""
    args = typing.get_args(annotation)
    origin = typing.get_origin(annotation)
    if origin in (typing.Union, types.UnionType) and type(None) in args:
        [inner] = [a for a in args if a is not type(None)]
        kind, sequence, _ = _kind(inner)
        if kind is not float or sequence:
            raise TypeError(f'only float | None may be optional, not {annotation!r}')
        return kind, False, True
    if origin is tuple:
        if len(args) != 2 or args[1] is not Ellipsis or args[0] not in (float, int, str):
            raise TypeError(f'tuple settings are tuple[float|int|str, ...], not {annotation!r}')
        return args[0], True, False
    if annotation in (float, int, bool, str):
        return annotation, False, False
    raise TypeError(f'unsupported setting type {annotation!r}')


def fields(cls: type[Settings] | Settings) -> tuple[Field, ...]:
    """The settings of ``cls``, in declaration order."""
    cls = cls if isinstance(cls, type) else type(cls)
    cached = cls.__dict__.get('_afv_fields')
    if cached is not None:
        return cached
    hints = typing.get_type_hints(cls)
    out = []
    for f in dataclasses.fields(cls):
        spec = f.metadata.get(SPEC_KEY)
        if spec is None:
            raise TypeError(f'{cls.__name__}.{f.name}: make it with afv_interfaces.specs.setting')
        kind, sequence, optional = _kind(hints[f.name])
        out.append(Field(f.name, kind, sequence, optional, f.default, spec))
    result = tuple(out)
    cls._afv_fields = result
    return result


def field(cls: type[Settings] | Settings, name: str) -> Field:
    for f in fields(cls):
        if f.name == name:
            return f
    raise KeyError(name)


@dataclass(frozen=True)
class Settings:
    """Base of every settings class: checks each field, then :meth:`check_together`."""

    def __post_init__(self) -> None:
        for f in fields(self):
            object.__setattr__(self, f.name, f.check(getattr(self, f.name),
                                                     type(self).source_name()))
        self.check_together()

    @classmethod
    def source_name(cls) -> str:
        """How messages name these settings (override: 'seat-opt request', ...)."""
        return ''

    def check_together(self) -> None:
        """Checks across fields; raise :class:`SpecError` naming the fields."""

    @classmethod
    def json_schema_extras(cls) -> dict[str, dict[str, Any]]:
        """Extra JSON Schema keywords per field, for the checks of :meth:`check_together`.

        Only what JSON Schema can express, e.g. ``{'weights': {'contains':
        {'exclusiveMinimum': 0}}}``.
        """
        return {}

    def replace(self: S, **changes: Any) -> S:
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        return {f.name: (list(v) if isinstance(v := getattr(self, f.name), tuple) else v)
                for f in fields(self)}


def unknown_keys_message(unknown: Sequence[str], known: Sequence[str]) -> str:
    """"'metod' (did you mean 'method'?), 'x'" for keys that are not settings."""
    parts = []
    for key in unknown:
        close = difflib.get_close_matches(str(key), list(known), n=1)
        parts.append(f'{key!r}' + (f' (did you mean {close[0]!r}?)' if close else ''))
    return ', '.join(parts)


def from_mapping(cls: type[S], values: Mapping[str, Any], source: str = '',
                 base: S | None = None) -> S:
    """``cls`` from ``values`` over ``base`` (default: the defaults); unknown keys refused."""
    if not isinstance(values, Mapping):
        raise SpecError(f'{source or cls.source_name() or cls.__name__}: expected a mapping of '
                        f'setting names to values, got {type(values).__name__}')
    names = [f.name for f in fields(cls)]
    unknown = [key for key in values if key not in names]
    if unknown:
        where = source or cls.source_name() or cls.__name__
        raise SpecError(f'{where}: unknown setting(s) {unknown_keys_message(unknown, names)}; '
                        f'expected one of {", ".join(names)}')
    start = base if base is not None else cls()
    return dataclasses.replace(start, **dict(values))


# --- command line ------------------------------------------------------------------------
def help_text(f: Field) -> str:
    unit = f' [{f.spec.unit}]' if f.spec.unit else ''
    default = f.default
    if f.optional and default is None:
        shown = 'none'
    elif isinstance(default, tuple):
        shown = ' '.join(str(v) for v in default)
    else:
        shown = f'{default:g}' if isinstance(default, float) else str(default)
    return f'{f.spec.description}{unit}: {f.expectation()} (default: {shown})'


_GIVEN = '_afv_given'


def _remember(namespace: argparse.Namespace, dest: str) -> None:
    given = getattr(namespace, _GIVEN, None)
    if given is None:
        given = set()
        setattr(namespace, _GIVEN, given)
    given.add(dest)


class _Store(argparse.Action):
    """Store the value, and remember that the option was given (:func:`given_options`)."""

    def __call__(self, parser, namespace, values, option_string=None):
        setattr(namespace, self.dest, values)
        _remember(namespace, self.dest)


class _StoreBoolean(argparse.BooleanOptionalAction):
    """``--x``/``--no-x``, remembering that the option was given."""

    def __call__(self, parser, namespace, values, option_string=None):
        super().__call__(parser, namespace, values, option_string)
        _remember(namespace, self.dest)


def given_options(namespace: argparse.Namespace) -> frozenset[str]:
    """The settings whose options :func:`add_options` made were on the command line.

    The value of an option left out is its default: this tells a default from a value typed.
    """
    return frozenset(getattr(namespace, _GIVEN, ()))


def add_options(parser: argparse.ArgumentParser | Any, cls: type[Settings],
                names: Iterable[str] | None = None, skip: Iterable[str] = ()) -> None:
    """One option per setting (``--seat-stiffness``); its default is the spec's own object."""
    wanted = None if names is None else set(names)
    for f in fields(cls):
        if f.name in skip or (wanted is not None and f.name not in wanted):
            continue
        kwargs: dict[str, Any] = {'dest': f.name, 'default': f.default, 'help': help_text(f)}
        if f.kind is bool:
            kwargs['action'] = _StoreBoolean
        else:
            kwargs['action'] = _Store
            kwargs['type'] = (_parse_none if f.optional else
                              parse_number if f.kind is float else f.kind)
            if f.spec.choices is not None:
                kwargs['choices'] = f.spec.choices
            else:
                kwargs['metavar'] = (f.spec.unit.replace(' ', '') or f.kind.__name__).upper()
            if f.sequence:
                kwargs['nargs'] = f.spec.length or '+'
        parser.add_argument(f.option, **kwargs)


def parse_number(text: str) -> float:
    """A number option's text; NaN and infinity go on to the setting's check, which refuses
    them naming the option and its range.
    """
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'expected a number, got {text!r}') from None


def _parse_none(text: str) -> float | None:
    """An optional number's option: 'none' is None (as leaving the option out); NaN is
    refused by the setting's check like any other value out of its range.
    """
    return None if text.strip().lower() == 'none' else parse_number(text)


def from_options(cls: type[S], namespace: argparse.Namespace, **extra: Any) -> S:
    """``cls`` from the options :func:`add_options` made (missing ones keep their default)."""
    values = {f.name: getattr(namespace, f.name) for f in fields(cls)
              if hasattr(namespace, f.name)}
    values.update(extra)
    return cls(**values)


# --- JSON schema ---------------------------------------------------------------------------
_JSON_TYPES = {float: 'number', int: 'integer', bool: 'boolean', str: 'string'}


def json_schema(cls: type[Settings], title: str | None = None) -> dict[str, Any]:
    """JSON Schema (draft 2020-12) of the settings as a request object."""
    properties: dict[str, Any] = {}
    for f in fields(cls):
        item: dict[str, Any] = {'type': _JSON_TYPES[f.kind]}
        s = f.spec
        if s.choices is not None:
            item['enum'] = list(s.choices)
        if s.minimum is not None:
            item['minimum'] = s.minimum
        if s.above is not None:
            item['exclusiveMinimum'] = s.above
        if s.maximum is not None:
            item['maximum'] = s.maximum
        if f.sequence:
            item = {'type': 'array', 'items': item}
            if s.length is not None:
                item['minItems'] = item['maxItems'] = s.length
            elif s.min_length is not None:
                item['minItems'] = s.min_length
            if s.unique:
                item['uniqueItems'] = True
        item.update(cls.json_schema_extras().get(f.name, {}))
        if f.optional:
            item = {'anyOf': [item, {'type': 'null'}]}
        default = f.default
        item['default'] = list(default) if isinstance(default, tuple) else default
        item['description'] = s.description + (f' [{s.unit}]' if s.unit else '')
        properties[f.name] = item
    return {'$schema': 'https://json-schema.org/draft/2020-12/schema',
            'title': title or cls.__name__, 'type': 'object', 'properties': properties,
            'additionalProperties': False}


# --- requests that name their kind ---------------------------------------------------------
def tagged_json_schema(variants: Mapping[str, type[Settings]], tag: str, title: str,
                       description: str = '') -> dict[str, Any]:
    """JSON Schema of a request that names its kind in ``tag`` and carries that kind's settings.

    ``variants`` maps each value of ``tag`` (``'comfort'``) to its settings class; the schema
    has one ``oneOf`` branch per variant, each refusing the settings of the others.
    """
    branches = []
    for value, cls in variants.items():
        branch = json_schema(cls, title=f'{tag} {value}')
        del branch['$schema']
        branch['properties'] = {tag: {'const': value}, **branch['properties']}
        branch['required'] = [tag]
        branches.append(branch)
    schema: dict[str, Any] = {'$schema': 'https://json-schema.org/draft/2020-12/schema',
                              'title': title}
    if description:
        schema['description'] = description
    schema.update({'type': 'object', 'required': [tag],
                   'properties': {tag: {'enum': list(variants)}}, 'oneOf': branches})
    return schema


def from_tagged_mapping(variants: Mapping[str, type[S]], values: Mapping[str, Any], tag: str,
                        source: str = '') -> S:
    """The settings of the kind ``values[tag]`` names, from the other keys of ``values``."""
    where = f'{source}: ' if source else ''
    if not isinstance(values, Mapping):
        raise SpecError(f'{where}expected a mapping with {tag!r} and settings, got '
                        f'{type(values).__name__}')
    kinds = ', '.join(variants)
    if tag not in values:
        close = [key for key in values if difflib.get_close_matches(str(key), [tag], n=1)]
        hint = f' ({unknown_keys_message(close, [tag])})' if close else ''
        raise SpecError(f'{where}{tag}: missing{hint}; expected one of {kinds}')
    kind = values[tag]
    if not isinstance(kind, str) or kind not in variants:
        raise SpecError(f'{where}{tag}: expected one of {kinds}, got {kind!r}')
    cls = variants[kind]
    rest = {key: value for key, value in values.items() if key != tag}
    return from_mapping(cls, rest, source=f'{source} ({tag} {kind})' if source else
                        f'{tag} {kind}')
