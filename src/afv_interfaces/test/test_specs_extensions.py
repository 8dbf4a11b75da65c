"""Additions to the settings specs: kept identities, list lengths, tagged requests, prefixes."""
from dataclasses import dataclass
from typing import ClassVar

import pytest

from afv_interfaces.specs import (
    Settings,
    SpecError,
    field,
    from_tagged_mapping,
    json_schema,
    setting,
    tagged_json_schema,
)


@dataclass(frozen=True)
class Sweep(Settings):
    kind: ClassVar[str] = 'sweep'
    speeds_kmh: tuple[float, ...] = setting([20.0, 40.0], 'speeds', unit='km/h', above=0.0,
                                            min_length=1)
    outputs: tuple[str, ...] = setting(['seat'], 'outputs', choices=('seat', 'head'),
                                       unique=True)
    weights: tuple[float, ...] = setting([1.0, 1.0], 'weights, not all 0', minimum=0.0,
                                         length=2)

    def check_together(self) -> None:
        if not any(self.weights):
            raise SpecError('weights: at least one must be > 0')

    @classmethod
    def json_schema_extras(cls):
        return {'weights': {'contains': {'exclusiveMinimum': 0}}}


@dataclass(frozen=True)
class Single(Settings):
    speed_kmh: float = setting(40.0, 'speed', unit='km/h', above=0.0)


def test_a_default_tuple_stays_the_specs_own_object():
    assert Sweep().speeds_kmh is field(Sweep, 'speeds_kmh').default
    given = (30.0, 50.0)
    assert Sweep(speeds_kmh=given).speeds_kmh is given          # already checked: kept
    assert Sweep(speeds_kmh=[30, 50]).speeds_kmh == (30.0, 50.0)   # converted: a new tuple


@pytest.mark.parametrize('changes, words', [
    ({'speeds_kmh': ()}, ['speeds_kmh', 'at least 1', '0 value(s)']),
    ({'outputs': ('seat', 'seat')}, ['outputs', 'different', 'repeated']),
])
def test_min_length_and_unique_are_checked(changes, words):
    with pytest.raises(SpecError) as error:
        Sweep(**changes)
    for word in words:
        assert word in str(error.value)


def test_json_schema_has_lengths_uniqueness_and_the_extras():
    jsonschema = pytest.importorskip('jsonschema')
    schema = json_schema(Sweep)
    props = schema['properties']
    assert props['speeds_kmh']['minItems'] == 1 and props['outputs']['uniqueItems'] is True
    assert props['weights']['contains'] == {'exclusiveMinimum': 0}
    for bad in ({'speeds_kmh': []}, {'outputs': ['seat', 'seat']}, {'weights': [0, 0]}):
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.validate(bad, schema)
        with pytest.raises(SpecError):
            Sweep(**bad)


VARIANTS = {'sweep': Sweep, 'single': Single}


def test_a_tagged_request_is_parsed_by_its_kind():
    assert from_tagged_mapping(VARIANTS, {'kind': 'single', 'speed_kmh': 30}, 'kind') == Single(
        speed_kmh=30.0)
    assert from_tagged_mapping(VARIANTS, {'kind': 'sweep'}, 'kind') == Sweep()


@pytest.mark.parametrize('values, words', [
    ({'knd': 'single'}, ["kind: missing", "'knd' (did you mean 'kind'?)"]),
    ({'kind': 'other'}, ['kind: expected one of sweep, single', "'other'"]),
    ({'kind': 'single', 'outputs': ['seat']}, ['request (kind single)', "unknown setting(s) "
                                                                        "'outputs'"]),
    ({'kind': 'single', 'speed_kmh': -1.0}, ['speed_kmh', '> 0']),
    ([1, 2], ['request', 'mapping']),
])
def test_a_bad_tagged_request_is_refused_naming_the_key(values, words):
    with pytest.raises(SpecError) as error:
        from_tagged_mapping(VARIANTS, values, 'kind', source='request')
    for word in words:
        assert word in str(error.value), str(error.value)


def test_the_tagged_schema_refuses_what_the_parser_refuses():
    jsonschema = pytest.importorskip('jsonschema')
    schema = tagged_json_schema(VARIANTS, 'kind', 'a request')
    for good in ({'kind': 'single'}, {'kind': 'sweep', 'outputs': ['head']}):
        jsonschema.validate(good, schema)
        from_tagged_mapping(VARIANTS, good, 'kind')
    for bad in ({'knd': 'single'}, {'kind': 'other'}, {'kind': 'single', 'outputs': ['seat']},
                {'kind': 'single', 'speed_kmh': 0}):
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.validate(bad, schema)
        with pytest.raises(SpecError):
            from_tagged_mapping(VARIANTS, bad, 'kind')


@pytest.mark.ros
def test_ros_parameters_under_a_prefix():
    import rclpy
    from rclpy.parameter import Parameter

    from afv_interfaces.ros_parameters import check_update, current, declare, to_parameters
    from afv_interfaces.testing import ros_context
    with ros_context() as ctx:
        node = rclpy.create_node('prefix_test', context=ctx, parameter_overrides=[
            Parameter('sweep.speeds_kmh', value=[10.0])])
        try:
            settings = declare(node, Sweep, prefix='sweep.')
            assert settings.speeds_kmh == (10.0,) and not node.has_parameter('speeds_kmh')
            assert node.get_parameter('sweep.outputs').value is field(Sweep, 'outputs').default
            assert node.describe_parameter('sweep.weights').name == 'sweep.weights'
            result = check_update(node, Sweep, [Parameter('sweep.weights', value=[0.0, 0.0])],
                                  prefix='sweep.')
            assert not result.successful
            assert result.reason == 'sweep.weights: at least one must be > 0'
            # a parameter of the same name outside the prefix is not this class's
            assert check_update(node, Sweep, [Parameter('weights', value=[0.0, 0.0])],
                                prefix='sweep.').successful
            typed = to_parameters(Sweep, {'outputs': (), 'weights': (1.0, 2.0)}, 'sweep.')
            assert [(p.name, p.type_) for p in typed] == [
                ('sweep.outputs', Parameter.Type.STRING_ARRAY),
                ('sweep.weights', Parameter.Type.DOUBLE_ARRAY)]
            assert all(r.successful for r in node.set_parameters(typed))
            assert current(node, Sweep, prefix='sweep.').outputs == ()
        finally:
            node.destroy_node()
