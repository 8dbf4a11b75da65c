"""Run planning (no ROS): settings -> sampler and sample count, refused settings."""
import pytest

from afv_terrain.profiles import ProfileError
from afv_terrain.run import TerrainSettings, plan_run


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


@pytest.mark.parametrize('changes, message', [
    ({'profile': 'cobbles'}, 'cobbles'),
    ({'speed_kmh': 0.0}, 'speed'),
    ({'iso_class': 'Z'}, 'road_class'),
    ({'profile': 'csv', 'csv_path': '/nonexistent/profile.csv'}, 'cannot read'),
    ({'model_preset': 'nope'}, 'preset'),
])
def test_refused_settings(changes, message):
    with pytest.raises(ValueError, match=message):
        plan_run(TerrainSettings(**changes))
    assert issubclass(ProfileError, ValueError)
