"""Run planning (no ROS): settings -> sampler and sample count, refused settings."""
import pytest

from afv_dynamics.model.params import ParameterFileError
from afv_terrain.profiles import ProfileError
from afv_terrain.profiles.base import ProfileFileError
from afv_terrain.run import LIMITS, SettingError, TerrainSettings, check_settings, plan_run
from afv_terrain.wheels import SamplingError


def test_default_run_is_the_paper_case():
    run = plan_run(TerrainSettings())
    assert run.profile.name == 'paper-track'
    assert run.sampler.speed == pytest.approx(40.0 / 3.6)
    assert run.sample_count == 6000                     # 6 s at 1000 Hz
    values = run.start_values()
    assert float(values['lag_wheel_2']) == pytest.approx(0.072, abs=5e-4)
    assert float(values['lag_wheel_5']) == pytest.approx(0.297, abs=5e-4)
    assert run.done_values(6000)['duration'] == '6'


def test_duration_zero():
    assert plan_run(TerrainSettings(profile='sinusoid', duration_s=0.0)).sample_count is None
    bump = plan_run(TerrainSettings(profile='bump', wavelength=2.0, duration_s=0.0,
                                    sample_rate_hz=100.0))
    assert bump.sample_count == int((2.0 + 5.2) / (40.0 / 3.6) * 100.0) + 1


@pytest.mark.parametrize('changes, error, message', [
    ({'profile': 'cobbles'}, ProfileError, 'cobbles'),
    ({'speed_kmh': 0.0}, SamplingError, 'speed'),
    ({'iso_class': 'Z'}, ProfileError, 'iso_class'),
    ({'profile': 'csv', 'csv_path': '/nonexistent/profile.csv'}, ProfileFileError,
     'cannot read'),
    ({'model_preset': 'nope'}, ParameterFileError, 'preset'),
])
def test_refused_settings(changes, error, message):
    """Each refusal is the area's own error (what the node and CLI catch), naming the field."""
    with pytest.raises(error, match=message):
        plan_run(TerrainSettings(**changes))


# --- the range table (LIMITS): one source for the node's descriptors and the core ----------


@pytest.mark.parametrize('field, value, rule', [
    ('speed_kmh', 1e6, '0 < speed <= 150 km/h, got 1e+06'),
    ('speed_kmh', 0.0, '0 < speed <= 150 km/h, got 0'),
    ('duration_s', -1.0, '0 <= duration <= 86400 s, got -1'),
    ('duration_s', float('nan'), '0 <= duration <= 86400 s, got nan'),
    ('sample_rate_hz', 0.0, '1 <= rate <= 10000 Hz, got 0'),
    ('amplitude', -1.0, '0 <= amplitude <= 2 m, got -1'),
    ('wavelength', 0.0, '0.01 <= wavelength <= 1000 m, got 0'),
    ('seed', -1, '0 <= seed <= 2147483647, got -1'),
    ('road_length', float('inf'), '1 <= road length <= 100000 m, got inf'),
])
def test_out_of_range_settings_are_refused_naming_field_or_label(field, value, rule):
    settings = TerrainSettings(**{field: value})
    with pytest.raises(SettingError) as error:
        plan_run(settings)
    assert str(error.value) == f'{field}: expected {rule}'
    with pytest.raises(SettingError) as error:
        check_settings(settings, labels={field: '--the-option'})
    assert str(error.value) == f'--the-option: expected {rule}'


@pytest.mark.parametrize('field', sorted(LIMITS))
def test_every_limit_is_inclusive_where_it_says_so(field):
    """The edges: accepted unless the rule says '<' (an open end); just outside: refused."""
    limits = LIMITS[field]
    step = 1 if limits.integer else 1e-9 * max(1.0, abs(limits.high))
    check_settings(TerrainSettings(**{field: limits.high}))
    with pytest.raises(SettingError):
        check_settings(TerrainSettings(**{field: limits.high + step}))
    with pytest.raises(SettingError):
        check_settings(TerrainSettings(**{field: limits.low - step}))
    if limits.low_open:
        with pytest.raises(SettingError):
            check_settings(TerrainSettings(**{field: limits.low}))
    else:
        check_settings(TerrainSettings(**{field: limits.low}))


def test_wrong_types_are_refused():
    with pytest.raises(SettingError, match="seed: expected an integer, .*got 1.5"):
        check_settings(TerrainSettings(seed=1.5))
    with pytest.raises(SettingError, match="speed_kmh: expected a number, .*got 'fast'"):
        check_settings(TerrainSettings(speed_kmh='fast'))
    with pytest.raises(SettingError, match='seed: expected an integer'):
        check_settings(TerrainSettings(seed=True))


def test_the_defaults_are_inside_the_table():
    check_settings(TerrainSettings())
