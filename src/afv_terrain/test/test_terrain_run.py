"""Run planning (no ROS): settings -> sampler and sample count, refused settings."""
import pytest

from afv_interfaces.specs import SpecError, fields
from afv_terrain.profiles import ProfileError
from afv_terrain.run import LIMITS, SettingError, TerrainSettings, plan_run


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
    bump = plan_run(TerrainSettings(profile='bump', wavelength_m=2.0, duration_s=0.0,
                                    sample_rate_hz=100.0))
    assert bump.sample_count == int((2.0 + 5.2) / (40.0 / 3.6) * 100.0) + 1


@pytest.mark.parametrize('changes, error, message', [
    ({'profile': 'cobbles'}, SettingError, 'cobbles'),
    ({'speed_kmh': 0.0}, SettingError, 'speed'),
    ({'road_class': 'Z'}, SettingError, 'road_class'),
    ({'profile': 'csv', 'csv_path': '/nonexistent/profile.csv'}, ProfileError,
     'cannot read'),
])
def test_refused_settings(changes, error, message):
    """Each refusal is the area's own error (what the node and CLI catch), naming the field:
    a setting refused by its spec is the terrain run's SettingError (a SpecError, and no
    profile or sampling error: one area each), a profile file that cannot be read a
    ProfileError.
    """
    with pytest.raises(error, match=message):
        plan_run(TerrainSettings(**changes))


# --- the ranges: the settings' specs, one source for the node's descriptors and the core ---


@pytest.mark.parametrize('field, value, rule', [
    ('speed_kmh', 1e6, 'a number > 0 and <= 150 (km/h), got 1000000.0'),
    ('speed_kmh', 0.0, 'a number > 0 and <= 150 (km/h), got 0.0'),
    ('duration_s', -1.0, 'a number >= 0 and <= 86400 (s), got -1.0'),
    ('duration_s', float('nan'), 'a number >= 0 and <= 86400 (s), got nan'),
    ('sample_rate_hz', 0.0, 'a number >= 1 and <= 10000 (Hz), got 0.0'),
    ('amplitude_m', -1.0, 'a number >= 0 and <= 2 (m), got -1.0'),
    ('wavelength_m', 0.0, 'a number >= 0.01 and <= 1000 (m), got 0.0'),
    ('road_seed', -1, 'an integer >= 0 and <= 2.14748e+09, got -1'),
    ('road_length_m', float('inf'), 'a number >= 1 and <= 100000 (m), got inf'),
])
def test_out_of_range_settings_are_refused_naming_the_field(field, value, rule):
    with pytest.raises(SettingError) as error:
        TerrainSettings(**{field: value})
    assert str(error.value) == f'{field}: expected {rule}'
    assert isinstance(error.value, SpecError)           # what the CLI and the specs catch


@pytest.mark.parametrize('field', sorted(LIMITS))
def test_every_limit_is_inclusive_where_it_says_so(field):
    """The edges: accepted unless the rule says '<' (an open end); just outside: refused."""
    spec = LIMITS[field].spec
    low, high = (spec.above if spec.above is not None else spec.minimum), spec.maximum
    step = 1 if LIMITS[field].kind is int else 1e-9 * max(1.0, abs(high))
    TerrainSettings(**{field: high})
    with pytest.raises(SettingError):
        TerrainSettings(**{field: high + step})
    with pytest.raises(SettingError):
        TerrainSettings(**{field: low - step})
    if spec.above is not None:
        with pytest.raises(SettingError):
            TerrainSettings(**{field: low})
    else:
        TerrainSettings(**{field: low})


def test_limits_are_a_view_of_the_specs():
    """LIMITS is not a second table: each entry is its field's spec range."""
    numeric = {f.name: f for f in fields(TerrainSettings)
               if f.kind in (int, float) and not f.sequence}
    assert set(LIMITS) == set(numeric)
    for name, spec_field in LIMITS.items():
        assert spec_field is numeric[name]


def test_wrong_types_are_refused():
    with pytest.raises(SettingError, match="road_seed: expected an integer.*got 1.5"):
        TerrainSettings(road_seed=1.5)
    with pytest.raises(SettingError, match="speed_kmh: expected a number.*got 'fast'"):
        TerrainSettings(speed_kmh='fast')
    with pytest.raises(SettingError, match='road_seed: expected an integer'):
        TerrainSettings(road_seed=True)


def test_the_defaults_are_the_paper_run():
    """The paper's case (section 2.2): its track at 40 km/h, here 6 s at 1 kHz."""
    settings = TerrainSettings()
    assert (settings.profile, settings.speed_kmh, settings.amplitude_m,
            settings.wavelength_m) == ('paper-track', 40.0, 0.15, 4.0)
    assert (settings.duration_s, settings.sample_rate_hz) == (6.0, 1000.0)
