"""Wheel sampling: lags, per-wheel windows of the paper track, road velocity."""
import math

import numpy as np
import pytest

from afv_dynamics.model.params import load_preset
from afv_terrain.profiles import CosineBumps, Sinusoid, make_profile
from afv_terrain.wheels import (
    SamplingError,
    WheelSampler,
    iter_wheel_inputs,
    sample_wheel_inputs,
    speed_from_kmh,
    wheel_lags,
)

SPEED = 40.0 / 3.6          # 40 km/h in m/s, independent of speed_from_kmh
AMPLITUDE, WAVELENGTH = 0.15, 4.0


@pytest.fixture(scope='module')
def positions():
    return load_preset('plausible').vehicle.wheel_positions


def test_preset_positions_are_the_signed_ones(positions):
    assert positions == pytest.approx([2.5, 1.7, 0.8, 0.0, -0.8, -1.6, -2.7])


def test_lags_match_errata_4(positions):
    lags = wheel_lags(positions, speed_from_kmh(40.0))
    assert lags[0] == 0.0
    assert lags[1] == pytest.approx(0.072, abs=5e-4)       # paper alpha1 (ERRATA 4)
    assert lags[4] == pytest.approx(0.297, abs=5e-4)       # 3.3 m behind wheel 1, not 1.7 m
    assert lags == pytest.approx((2.5 - np.array(positions)) / SPEED)


def test_paper_track_matches_the_corrected_time_formula(positions):
    """a_i(t) = A'/2 (1 - cos(w (t - lag_i))) on lag_i <= t <= lag_i + 2 lambda / V, else 0."""
    inputs = sample_wheel_inputs(make_profile('paper-track'), positions, SPEED, 2.0, 1000.0)
    omega = 2.0 * math.pi * SPEED / WAVELENGTH
    lag = (positions[0] - np.asarray(positions)) / SPEED
    t = inputs.time[:, None]
    inside = (t >= lag) & (t <= lag + 2.0 * WAVELENGTH / SPEED)
    expected = np.where(inside, 0.5 * AMPLITUDE * (1.0 - np.cos(omega * (t - lag))), 0.0)
    np.testing.assert_allclose(inputs.displacement, expected, atol=1e-12)
    # The windows really are shifted: before its lag (and after its window) each wheel is at 0.
    for wheel in range(7):
        before = inputs.time < lag[wheel] - 1e-9
        after = inputs.time > lag[wheel] + 2.0 * WAVELENGTH / SPEED + 1e-9
        assert np.all(inputs.displacement[before, wheel] == 0.0)
        assert np.all(inputs.displacement[after, wheel] == 0.0)
        assert inputs.displacement[~before & ~after, wheel].max() > 0.99 * AMPLITUDE


def test_paper_track_peaks_at_a_prime(positions):
    sampler = WheelSampler(CosineBumps(), positions, SPEED)
    lag = (positions[0] - np.asarray(positions)) / SPEED
    for quarter, value in ((0.5, AMPLITUDE), (1.0, 0.0), (1.5, AMPLITUDE), (2.0, 0.0)):
        at = sampler.sample(lag + quarter * WAVELENGTH / SPEED)     # one time per wheel
        np.testing.assert_allclose(np.diag(at.displacement), value, atol=1e-12)
    assert sampler.sample([0.0]).displacement.max() == 0.0          # nothing before the start


def test_lead_in_delays_every_window():
    track = CosineBumps(start=10.0)
    inputs = WheelSampler(track, [1.0, 0.0], SPEED).sample(np.array([10.0, 11.0]) / SPEED)
    assert inputs.displacement[0].tolist() == [0.0, 0.0]
    assert inputs.displacement[1, 1] == pytest.approx(0.0, abs=1e-15)
    assert inputs.displacement[1, 0] == pytest.approx(0.5 * AMPLITUDE * (1 - math.cos(math.pi / 2)))


@pytest.mark.parametrize('profile', [
    CosineBumps(), Sinusoid(0.05, 3.0), make_profile('bump', amplitude=0.1, wavelength=1.5),
    make_profile('iso8608', road_class='D', seed=3, length=200.0)], ids=lambda p: p.name)
def test_velocity_is_the_time_derivative_of_displacement(profile, positions):
    """Independent oracle: a central difference of the displacement at dt = 1e-7 s."""
    sampler = WheelSampler(profile, positions, SPEED)
    t = np.linspace(0.0, 1.5, 301)
    dt = 1e-7
    difference = ((sampler.sample(t + dt).displacement - sampler.sample(t - dt).displacement)
                  / (2 * dt))
    velocity = sampler.sample(t).velocity
    # At a window edge the (1 - cos) shape has a kink in z'', so the difference is off by O(dt).
    np.testing.assert_allclose(velocity, difference, atol=1e-5 * max(1.0, np.abs(velocity).max()))


def test_sinusoid_velocity_closed_form(positions):
    amplitude, wavelength = 0.05, 3.0
    inputs = sample_wheel_inputs(Sinusoid(amplitude, wavelength), positions, SPEED, 1.0, 500.0)
    omega = 2.0 * math.pi * SPEED / wavelength
    lag = (positions[0] - np.asarray(positions)) / SPEED
    phase = omega * (inputs.time[:, None] - lag)
    np.testing.assert_allclose(inputs.displacement, amplitude * np.sin(phase), atol=1e-12)
    np.testing.assert_allclose(inputs.velocity, amplitude * omega * np.cos(phase), atol=1e-10)


def test_batch_times_and_counts(positions):
    inputs = sample_wheel_inputs(CosineBumps(), positions, SPEED, 6.0, 1000.0)
    assert inputs.displacement.shape == inputs.velocity.shape == (6000, 7)
    np.testing.assert_allclose(np.diff(inputs.time), 1e-3, rtol=1e-9)
    assert inputs.time[0] == 0.0
    # duration 0: the whole pass, until wheel 7 leaves the track at lag_7 + 2 lambda / V
    sampler = WheelSampler(CosineBumps(), positions, SPEED)
    end = (2.5 + 2.7) / SPEED + 8.0 / SPEED
    assert sampler.sample_count(0.0, 1000.0) == math.floor(end * 1000.0) + 1
    assert WheelSampler(Sinusoid(), positions, SPEED).sample_count(0.0, 1000.0) is None


def test_chunks_equal_the_batch(positions):
    profile = make_profile('iso8608', road_class='C', seed=5, length=200.0)
    batch = sample_wheel_inputs(profile, positions, SPEED, 0.5, 1000.0)
    chunks = list(iter_wheel_inputs(WheelSampler(profile, positions, SPEED), 1000.0, 0.5, 64))
    assert [len(c) for c in chunks] == [64] * 7 + [52]
    np.testing.assert_array_equal(np.concatenate([c.time for c in chunks]), batch.time)
    np.testing.assert_array_equal(np.concatenate([c.displacement for c in chunks]),
                                  batch.displacement)
    np.testing.assert_array_equal(np.concatenate([c.velocity for c in chunks]), batch.velocity)


@pytest.mark.parametrize('call, message', [
    (lambda p: WheelSampler(Sinusoid(), p, -1.0), 'speed'),
    (lambda p: WheelSampler(Sinusoid(), list(reversed(p)), 1.0), 'front wheel'),
    (lambda p: WheelSampler(Sinusoid(), p, 1.0).sample_count(-1.0, 100.0), 'duration'),
    (lambda p: WheelSampler(Sinusoid(), p, 1.0).sample_count(1.0, 0.0), 'sample_rate'),
    (lambda p: sample_wheel_inputs(Sinusoid(), p, 1.0, 0.0, 100.0), 'endless'),
])
def test_bad_sampling_arguments(call, message, positions):
    with pytest.raises(SamplingError, match=message):
        call(positions)
