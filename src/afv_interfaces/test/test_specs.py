"""Typed settings: checks, CLI options, JSON schema and ROS declarations from one class."""
import argparse
import math
from dataclasses import dataclass

import pytest

from afv_interfaces.specs import (
    Settings,
    SpecError,
    add_options,
    fields,
    from_mapping,
    from_options,
    json_schema,
    setting,
)


@dataclass(frozen=True)
class Example(Settings):
    stiffness_n_per_m: float = setting(20000.0, 'seat stiffness Kp', unit='N/m', above=0.0)
    damping_n_s_per_m: float = setting(500.0, 'seat damping Cp', unit='N s/m', minimum=0.0,
                                       maximum=1e5)
    population: int = setting(10, 'GA population', minimum=2)
    method: str = setting('comfort', 'what to optimise', choices=('comfort', 'ga'))
    pareto: bool = setting(False, 'also the Pareto front')
    bounds: tuple[float, ...] = setting([1.0, 2.0], 'search box', unit='m', above=0.0,
                                        length=2)
    topics: tuple[str, ...] = setting([], 'topics (empty: all)')
    seat_x_m: float | None = setting(None, 'seat position Xp (none: the preset)', unit='m',
                                     minimum=-3.0, maximum=3.0)

    def check_together(self) -> None:
        if self.bounds[0] > self.bounds[1]:
            raise SpecError(f'bounds: lower {self.bounds[0]:g} is above upper {self.bounds[1]:g}')


def test_defaults_are_valid_and_lists_are_tuples():
    e = Example()
    assert e.bounds == (1.0, 2.0) and e.topics == () and e.seat_x_m is None


@pytest.mark.parametrize('changes, words', [
    ({'stiffness_n_per_m': 0.0}, ['stiffness_n_per_m', '> 0', 'N/m', '0.0']),
    ({'stiffness_n_per_m': math.nan}, ['stiffness_n_per_m', 'nan']),
    ({'stiffness_n_per_m': math.inf}, ['stiffness_n_per_m', 'inf']),
    ({'damping_n_s_per_m': 2e5}, ['damping_n_s_per_m', '<= 100000']),
    ({'population': 2.5}, ['population', 'an integer']),
    ({'population': True}, ['population']),
    ({'method': 'annealing'}, ['method', 'one of comfort, ga', 'annealing']),
    ({'pareto': 'yes'}, ['pareto', 'true or false']),
    ({'bounds': (1.0,)}, ['bounds', 'a list of 2 values', '1 value']),
    ({'bounds': 'ab'}, ['bounds']),
    ({'bounds': (3.0, 2.0)}, ['bounds', 'lower 3 is above upper 2']),
    ({'seat_x_m': 1000.0}, ['seat_x_m', '<= 3', '1000']),
    ({'topics': ('a', 5)}, ['topics', '5']),
])
def test_refusals_name_field_value_and_expectation(changes, words):
    with pytest.raises(SpecError) as error:
        Example(**changes)
    text = str(error.value)
    assert '\n' not in text
    for word in words:
        assert word in text, text


def test_integral_floats_are_integers_and_nan_is_refused_even_where_none_is_allowed():
    e = Example(population=12.0, seat_x_m=None)
    assert e.population == 12 and isinstance(e.population, int) and e.seat_x_m is None
    with pytest.raises(SpecError, match=r'seat_x_m: expected .*, or none, got nan'):
        Example(seat_x_m=math.nan)


def test_mapping_refuses_unknown_keys_with_a_hint():
    with pytest.raises(SpecError, match=r"'metod' \(did you mean 'method'\?\)"):
        from_mapping(Example, {'metod': 'ga'}, source='request_json')
    assert from_mapping(Example, {'method': 'ga'}).method == 'ga'


def test_cli_defaults_are_the_spec_objects_and_options_round_trip():
    parser = argparse.ArgumentParser()
    add_options(parser, Example)
    defaults = parser.parse_args([])
    for f in fields(Example):
        assert getattr(defaults, f.name) is f.default         # the same object, not a copy
    args = parser.parse_args(['--stiffness-n-per-m', '3e4', '--bounds', '0.5', '4',
                              '--pareto', '--method', 'ga', '--seat-x-m', '-1.5'])
    e = from_options(Example, args)
    assert (e.stiffness_n_per_m, e.bounds, e.pareto, e.method, e.seat_x_m) == (
        30000.0, (0.5, 4.0), True, 'ga', -1.5)
    with pytest.raises(SystemExit):
        parser.parse_args(['--method', 'annealing'])            # choices come from the spec


def test_json_schema_says_types_ranges_and_defaults():
    schema = json_schema(Example)
    props = schema['properties']
    assert schema['additionalProperties'] is False
    assert props['stiffness_n_per_m'] == {
        'type': 'number', 'exclusiveMinimum': 0.0, 'default': 20000.0,
        'description': 'seat stiffness Kp [N/m]'}
    assert props['bounds']['type'] == 'array' and props['bounds']['minItems'] == 2
    assert props['method']['enum'] == ['comfort', 'ga']
    assert props['seat_x_m']['anyOf'][1] == {'type': 'null'}


def test_json_schema_accepts_the_defaults_and_refuses_what_the_class_refuses():
    jsonschema = pytest.importorskip('jsonschema')
    schema = json_schema(Example)
    jsonschema.validate(Example().to_dict(), schema)
    for bad in ({'stiffness_n_per_m': 0.0}, {'method': 'x'}, {'bounds': [1.0]}, {'nope': 1}):
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.validate(bad, schema)


@pytest.mark.ros
def test_ros_declarations_follow_the_spec():
    import rclpy
    from rclpy.parameter import Parameter

    from afv_interfaces.ros_parameters import (
        check_update,
        declare,
        settings_from_values,
        to_parameters,
    )
    from afv_interfaces.testing import ros_context
    with ros_context() as ctx:
        node = rclpy.create_node('spec_test', context=ctx, parameter_overrides=[
            Parameter('population', value=20)])
        try:
            settings = declare(node, Example)
            assert settings.population == 20 and settings.topics == ()
            # Every parameter has a value (what ros2 param get/dump needs), typed as declared,
            # but an optional one: declared without a value (None), dynamically typed.
            assert node.get_parameter('topics').type_ == Parameter.Type.STRING_ARRAY
            assert node.get_parameter('seat_x_m').type_ == Parameter.Type.NOT_SET
            assert settings.seat_x_m is None
            assert node.describe_parameter('seat_x_m').dynamic_typing
            # NaN is refused there like anywhere; a number is taken; unsetting is refused
            # (rclpy would delete the parameter); YAML's null (text to rcl) is none.
            nan = check_update(node, Example, [Parameter('seat_x_m', value=math.nan)])
            assert not nan.successful and 'seat_x_m' in nan.reason and 'nan' in nan.reason
            assert not check_update(node, Example, [Parameter('seat_x_m', value='0.5')]).successful
            assert check_update(node, Example, [Parameter('seat_x_m', value=0.5)]).successful
            unset = check_update(node, Example, [Parameter('seat_x_m', Parameter.Type.NOT_SET)])
            assert not unset.successful and 'cannot be unset' in unset.reason
            assert settings_from_values(Example, {'seat_x_m': 'null'}).seat_x_m is None
            assert [p.name for p in to_parameters(Example, {'seat_x_m': None,
                                                            'population': 3})] == ['population']
            d = node.describe_parameter('stiffness_n_per_m')
            assert d.floating_point_range[0].from_value > 0.0
            assert 'N/m' in d.description
            refused = node.set_parameters([Parameter('stiffness_n_per_m', value=-1.0)])[0]
            assert not refused.successful
            # Cross-field checks through the callback body.
            result = check_update(node, Example, [Parameter('bounds', value=[3.0, 2.0])])
            assert not result.successful and 'lower 3 is above upper 2' in result.reason
            assert check_update(node, Example, [Parameter('bounds', value=[0.1, 2.0])]).successful
        finally:
            node.destroy_node()
