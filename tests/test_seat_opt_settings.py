"""One source for every optimiser default: the request settings, the CLI, the node, the core
and the JSON schema of a request all hold the settings classes' own objects.

The schema oracle is an independent validator (jsonschema) run on requests made from each
field's spec: every value the settings refuse, the schema refuses too, and the other way.
"""
import inspect
import math
from pathlib import Path

import pytest

from afv_interfaces.specs import SpecError, fields
from afv_ride.cli.main import build_parser
from afv_seat_opt.settings import (
    REQUEST_TYPES,
    InvariantGaRequest,
    InvariantRunSettings,
    parameter_prefix,
    parse_request,
    request_dict,
    request_schema,
    schema_text,
)

SCHEMA_FILE = Path(__file__).resolve().parents[1] / 'docs/schemas/seat_opt_request.schema.json'


@pytest.mark.ros
def test_cli_node_and_core_defaults_are_the_same_objects():
    """For every setting of every method: the CLI option's default, the node's declared
    parameter, the settings the node runs and the request the core builds from
    ``{"method": ...}`` are the very object the settings class declares (``is``).
    """
    from afv_interfaces.ros_parameters import current
    from afv_interfaces.testing import ros_context
    from afv_seat_opt.nodes.seat_optimiser_node import SeatOptimiserNode
    parser = build_parser()
    with ros_context() as ctx:
        node = SeatOptimiserNode(context=ctx)
        try:
            for method, cls in REQUEST_TYPES.items():
                cli = parser.parse_args(['seat-opt', method])
                core = parse_request({'method': method})
                prefix = parameter_prefix(cls)
                in_force = current(node, cls, prefix=prefix)
                for f in fields(cls):
                    where = (method, f.name)
                    assert getattr(cli, f.name) is f.default, where
                    assert getattr(core, f.name) is f.default, where
                    assert getattr(in_force, f.name) is f.default, where
                    declared = node.get_parameter(prefix + f.name).value
                    # None: declared without a value
                    assert declared is f.default
        finally:
            node.destroy_node()


def test_core_functions_default_to_the_settings_objects():
    """The core's own keyword defaults and paper tables are the settings' objects too."""
    from afv_seat_opt.comfort_opt import ComfortProblem
    from afv_seat_opt.floor_base import floor_base, make_base, track_base
    from afv_seat_opt.invariant_points import PAPER_BOUNDS, PAPER_WEIGHTS
    from afv_seat_opt.two_dof import RATE_HZ
    run = {f.name: f.default for f in fields(InvariantRunSettings)}
    ga = {f.name: f.default for f in fields(InvariantGaRequest)}
    for function in (track_base, floor_base, make_base):
        parameters = inspect.signature(function).parameters
        for name in ('road', 'speed_kmh', 'preset', 'base', 'rate'):
            if name in parameters:
                expected = run['sample_rate_hz'] if name == 'rate' else run[name]
                assert parameters[name].default is expected, (function.__name__, name)
    assert RATE_HZ is run['sample_rate_hz']
    assert PAPER_BOUNDS['Ks'] is ga['cushion_stiffness_bounds_n_per_m']
    assert PAPER_WEIGHTS is ga['weights']
    problem = ComfortProblem()
    comfort = {f.name: f.default for f in fields(REQUEST_TYPES['comfort'])}
    assert problem.travel_limit_m is comfort['travel_limit_m']
    assert problem.settings.seat_stiffness_bounds_n_per_m is comfort[
        'seat_stiffness_bounds_n_per_m']


def test_the_schema_file_is_the_generated_schema():
    assert SCHEMA_FILE.read_text() == schema_text(), (
        'regenerate it: .venv/bin/python -m afv_seat_opt.settings > '
        'docs/schemas/seat_opt_request.schema.json')


def _bad_values(f):
    """Values each refused by one rule of the field's spec (type, range, choice, length)."""
    s = f.spec
    if f.kind is bool:
        scalar = ['yes', 1]
    elif f.kind is str:
        scalar = [5] + (['not-a-choice'] if s.choices else [])
    else:
        scalar = ['1', True] + ([2.5] if f.kind is int else [])
        if s.above is not None:
            scalar.append(s.above)
        if s.minimum is not None:
            scalar.append(s.minimum - 1)
        if s.maximum is not None:
            scalar.append(s.maximum * 2 + 1)
    if not f.sequence:
        return scalar
    good = list(f.default)
    out = [good[0] if good else 1.0]                        # not a list
    out += [[v] * len(good or [0]) for v in scalar]          # a bad item
    if s.length is not None:
        out.append(good[:-1])
    if s.min_length:
        out.append([])
    if s.unique:
        out.append([good[0], good[0]])
    return out


def _good_values(f):
    """Values at the edges of what the field's spec allows."""
    s = f.spec
    if f.kind is bool:
        return [True, False]
    if s.choices is not None:
        choices = list(s.choices)
        return [choices] if f.sequence else choices
    if f.kind is str:
        return ['some text']
    edges = [v for v in (s.minimum, s.maximum) if v is not None]
    if s.above is not None:
        edges.append(math.nextafter(s.above, math.inf) if f.kind is float else s.above + 1)
    edges = [int(v) if f.kind is int else v for v in edges] or [f.default or 1]
    if not f.sequence:
        return edges + ([None] if f.optional else [])
    return [[v, *f.default[1:]] for v in edges]          # the edge value in first place


def _cases(values_of):
    for method, cls in REQUEST_TYPES.items():
        for f in fields(cls):
            for value in values_of(f):
                yield pytest.param({'method': method, f.name: value},
                                   id=f'{method}.{f.name}={value!r}')


@pytest.mark.parametrize('request_', [
    *_cases(_bad_values),
    pytest.param({}, id='no method'),
    pytest.param({'method': 'annealing'}, id='unknown method'),
    pytest.param({'metod': 'comfort'}, id='a typo of method'),
    pytest.param({'method': 'comfort', 'travel_limt_m': 0.02}, id='a typo of a setting'),
    pytest.param({'method': 'comfort', 'base': 'floor'}, id="another method's setting"),
    pytest.param({'method': 'invariant-ga', 'weights': [0, 0, 0, 0]}, id='all weights 0'),
])
def test_a_request_the_settings_refuse_the_schema_refuses_too(request_):
    jsonschema = pytest.importorskip('jsonschema')
    with pytest.raises(SpecError):
        parse_request(request_)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(request_, request_schema())


@pytest.mark.parametrize('request_', [
    *_cases(_good_values),
    *(pytest.param({'method': m}, id=f'{m} defaults') for m in REQUEST_TYPES),
    *(pytest.param(request_dict(cls()), id=f'{m} in full') for m, cls in REQUEST_TYPES.items()),
])
def test_a_request_the_settings_take_the_schema_takes_too(request_):
    jsonschema = pytest.importorskip('jsonschema')
    parse_request(request_)
    jsonschema.validate(request_, request_schema())


def test_what_the_schema_cannot_check_it_says():
    """A reversed bound is refused by the settings only: JSON Schema cannot compare the
    items of an array; the schema's description says so.
    """
    jsonschema = pytest.importorskip('jsonschema')
    reversed_bounds = {'method': 'comfort', 'seat_damping_bounds_n_s_per_m': [5000, 50]}
    with pytest.raises(SpecError, match='lower bound 5000 is above upper bound 50'):
        parse_request(reversed_bounds)
    jsonschema.validate(reversed_bounds, request_schema())
    assert 'a lower bound above its upper bound' in request_schema()['description']
