"""A range outside a settings class: a spec field (``quantity``, ``narrowed``) whose
``check_number`` refuses in the '0 < speed <= 150 km/h' form, and its ``rule``.
"""
import math

import numpy as np
import pytest

from afv_interfaces.specs import SpecError, narrowed, quantity

HEIGHT = quantity('height_m', 'obstacle height', unit='m', above=0.0, maximum=2.0)
POINTS = quantity('points', 'grid points', kind=int, minimum=16, maximum=200_000)
RMS = quantity('rms_elevation_m', 'r.m.s. elevation', unit='m', above=0.0, maximum=1.0,
               label='r.m.s. elevation')


class OwnError(Exception):
    pass


def test_the_rule_reads_as_a_range():
    assert HEIGHT.rule() == '0 < height <= 2 m'
    assert POINTS.rule() == '16 <= points <= 200000'
    assert RMS.rule() == '0 < r.m.s. elevation <= 1 m'
    assert quantity('speed_kmh', 'speed', unit='km/h', minimum=5).rule() == '5 <= speed km/h'
    assert quantity('gain', 'gain').rule() == 'gain'


@pytest.mark.parametrize('value, expected', [
    (1.0, 1.0), (2.0, 2.0), (np.float32(0.5), 0.5), (1, 1.0), (np.int64(1), 1.0)])
def test_values_in_range_come_back_as_floats(value, expected):
    got = HEIGHT.check_number(value, 'height')
    assert got == expected and type(got) is float


@pytest.mark.parametrize('value, message', [
    (0.0, 'height: expected 0 < height <= 2 m, got 0'),
    (2.5, 'height: expected 0 < height <= 2 m, got 2.5'),
    (math.nan, 'height: expected 0 < height <= 2 m, got nan'),
    (math.inf, 'height: expected 0 < height <= 2 m, got inf'),
    ('1', "height: expected a number, 0 < height <= 2 m, got '1'"),
    (True, 'height: expected a number, 0 < height <= 2 m, got True'),
    (np.bool_(True), 'height: expected a number, 0 < height <= 2 m, got '),
])
def test_values_out_of_range_or_kind_are_refused_naming_the_label(value, message):
    with pytest.raises(SpecError) as error:
        HEIGHT.check_number(value, 'height')
    assert str(error.value).startswith(message)


def test_integers_refuse_fractions_and_take_numpy_integers():
    assert POINTS.check_number(np.int32(16), 'points') == 16
    assert type(POINTS.check_number(200_000, 'points')) is int
    for bad in (15, 200_001):
        with pytest.raises(SpecError, match=f'points: expected 16 <= points <= 200000, '
                                            f'got {bad}$'):
            POINTS.check_number(bad, 'points')
    with pytest.raises(SpecError, match='expected an integer, 16 <= points'):
        POINTS.check_number(20.5, 'points')


def test_the_error_class_and_the_reason_are_the_callers():
    with pytest.raises(OwnError, match=r'--height-m: expected 0 < height <= 2 m \(why\), '
                                       'got 3'):
        HEIGHT.check_number(3, '--height-m', ' (why)', error=OwnError)


def test_narrowed_keeps_the_field_and_replaces_a_bound():
    tall = narrowed(HEIGHT, above=None, minimum=0.5)
    assert tall.rule() == '0.5 <= height <= 2 m' and HEIGHT.rule() == '0 < height <= 2 m'
    assert tall.check_number(0.5, 'h') == 0.5
    with pytest.raises(SpecError):
        tall.check_number(0.4, 'h')
    assert tall.spec.description == HEIGHT.spec.description and tall.name == HEIGHT.name
