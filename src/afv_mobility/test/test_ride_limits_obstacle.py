"""Half-round obstacle runs against closed forms, finer steps and the standard batch run."""
import numpy as np
import pytest
from afv_mobility.ride_limits import (
    CROSSED,
    STANDARD_GRAVITY,
    Criterion,
    DisplacementSystem,
    ObstacleCase,
    ObstacleRun,
    PeakFilter,
    RideLimitError,
    SpeedScan,
    VehicleSpec,
    obstacle_record,
    ride_limit,
)
from scipy import special

from afv_dynamics.model import simulate
from afv_dynamics.model.batch import simulate_outputs_fast
from afv_dynamics.model.discretisation import discretise_foh
from afv_terrain.profiles import CosineBumps
from afv_terrain.wheels import sample_wheel_inputs, speed_from_kmh

NO_FILTER = PeakFilter(cutoff_hz=0.0)


def test_undamped_mass_rings_at_the_bessel_amplitude():
    """Mass x'' = w^2 (a - x): after a half-round of height h at speed V it rings.

    Its acceleration amplitude is w^2 pi h |J1(w h / V)| (the Fourier transform of the
    half-disc).
    """
    w, h, speed = 2 * np.pi * 2.0, 0.15, 3.0
    a = np.array([[0.0, 1.0], [-w * w, 0.0]])
    system = DisplacementSystem.eliminate_velocity(a, [[0.0], [w * w]], [[0.0], [0.0]], a[1],
                                                   [w * w], [0.0], [0.0])
    record = obstacle_record(system, h, speed, NO_FILTER, ObstacleRun(settle_s=1.0))
    after = record.time_s > 2 * h / speed
    amplitude = w * w * np.pi * h * abs(special.j1(w * h / speed))
    assert np.max(np.abs(record.acceleration[after])) == pytest.approx(amplitude, rel=1e-3)


def quarter_car():
    """Road -> tyre (k1, c1) -> wheel m1 -> suspension (k2, c2) -> body m2; body acceleration.

    The tyre damper makes the road velocity an input (B_v != 0), which the runs eliminate.
    """
    m1, m2, k1, c1, k2, c2 = 50.0, 400.0, 2.0e5, 2.0e3, 2.0e4, 1.5e3
    mass = np.diag([m1, m2])
    stiffness = np.array([[k1 + k2, -k2], [-k2, k2]])
    damping = np.array([[c1 + c2, -c2], [-c2, c2]])
    a = np.zeros((4, 4))
    a[0, 1] = a[2, 3] = 1.0
    a[np.ix_([1, 3], [0, 2])] = -np.linalg.solve(mass, stiffness)
    a[np.ix_([1, 3], [1, 3])] = -np.linalg.solve(mass, damping)
    b_disp, b_vel = np.zeros((4, 1)), np.zeros((4, 1))
    b_disp[1, 0], b_vel[1, 0] = k1 / m1, c1 / m1
    system = DisplacementSystem.eliminate_velocity(a, b_disp, b_vel, a[3], [0.0], [0.0], [0.0])
    # Body acceleration per road displacement: s^2 (c1 s + k1)(c2 s + k2) / D(s).
    numerator = np.polymul([1.0, 0.0, 0.0], np.polymul([c1, k1], [c2, k2]))
    denominator = np.polysub(np.polymul([m1, c1 + c2, k1 + k2], [m2, c2, k2]),
                             np.polymul([c2, k2], [c2, k2]))
    return system, numerator, denominator


def residual_vibration(numerator, denominator, height, speed, time):
    """y(t) = sum_p Res_p G * Z(p) e^{p t} once the obstacle is passed (t > 2 h / V).

    Z(s) = pi h I1(s T) e^{-s T} / s is the Laplace transform of the half-round met at
    t = 0 (T = h / V; integral over the half-disc: pi I1(x) / x).
    """
    duration = height / speed
    y = np.zeros(time.shape, dtype=complex)
    for pole in np.roots(denominator):
        residue = np.polyval(numerator, pole) / np.polyval(np.polyder(denominator), pole)
        transform = np.pi * height * special.iv(1, pole * duration) * np.exp(
            -pole * duration) / pole
        y += residue * transform * np.exp(pole * time)
    return y.real


def test_quarter_car_after_the_obstacle_matches_the_residue_closed_form():
    system, numerator, denominator = quarter_car()
    height, speed = 0.1, 5.0
    errors = []
    for rate in (None, 2 * ObstacleRun().rate_hz(height, speed)):
        record = obstacle_record(system, height, speed, NO_FILTER, ObstacleRun(settle_s=1.0),
                                 rate_hz=rate)
        after = record.time_s > 2 * height / speed + 1e-3
        expected = residual_vibration(numerator, denominator, height, speed,
                                      record.time_s[after])
        errors.append(np.max(np.abs(record.acceleration[after] - expected))
                      / np.max(np.abs(expected)))
    assert errors[0] < 1e-3
    # First-order hold on a road with square-root edges: the error falls like dt^1.5.
    assert errors[1] < errors[0] / 2


@pytest.mark.parametrize('preset, height, speed_kmh', [
    ('plausible', 0.2, 40.0), ('paper', 0.1, 10.0), ('paper', 0.3, 60.0)])
@pytest.mark.parametrize('zero_phase', [True, False])
def test_vehicle_peaks_agree_with_a_run_at_half_the_step(preset, height, speed_kmh,
                                                         zero_phase):
    system = VehicleSpec(preset).displacement_system()
    speed = speed_from_kmh(speed_kmh)
    peak_filter = PeakFilter(zero_phase=zero_phase)
    base = obstacle_record(system, height, speed, peak_filter)
    fine = obstacle_record(system, height, speed, peak_filter, rate_hz=2 * base.rate_hz)
    assert base.peak_m_s2 == pytest.approx(fine.peak_m_s2, rel=5e-4)
    assert base.peak_time_s == pytest.approx(fine.peak_time_s, abs=2.0 / base.rate_hz)


def test_eliminating_the_velocity_input_changes_nothing_on_a_smooth_road():
    """On a (1 - cos) bump, velocity samples or none: the same seat acceleration.

    The model's own batch run (displacement and velocity samples) against the
    displacement-only run.
    """
    vehicle = VehicleSpec('plausible', seat_x=0.7)
    system = vehicle.displacement_system()
    model = vehicle.model()
    speed, fs = speed_from_kmh(30.0), 4000.0
    bump = CosineBumps(amplitude=0.1, wavelength=1.0, cycles=1, start=0.5, name='bump')
    inputs = sample_wheel_inputs(bump, model.params.vehicle.wheel_positions, speed, 2.0, fs)
    reference = simulate(model, inputs.time, inputs.displacement,
                         inputs.velocity).output('seat.acceleration')
    shifted = simulate_outputs_fast(discretise_foh(system.a, system.b, 1.0 / fs),
                                    inputs.displacement, np.zeros(28), system.c[None, :],
                                    system.d[None, :])[:, 0]
    # The two use different holds (FOH on a and a' vs on a alone): both O(dt^2).
    assert np.max(np.abs(shifted - reference)) <= 1e-5 * np.max(np.abs(reference))


def test_filter_passes_the_band_and_removes_what_is_above():
    fs = 2000.0
    t = np.arange(4000) / fs
    low, high = np.sin(2 * np.pi * 5.0 * t), np.sin(2 * np.pi * 300.0 * t)
    for zero_phase in (True, False):
        peak_filter = PeakFilter(30.0, 4, zero_phase)
        out = peak_filter.apply(low + high, fs)
        middle = slice(1000, 3000)
        assert np.max(np.abs(out[middle] - peak_filter.apply(low, fs)[middle])) < 1e-3
    assert NO_FILTER.apply(high, fs) is high
    with pytest.raises(RideLimitError, match='Nyquist'):
        PeakFilter(1500.0).apply(low, fs)


def test_obstacle_limit_end_to_end():
    case = ObstacleCase(vehicle=VehicleSpec('plausible'), height_m=0.3,
                        criterion=Criterion('peak-g', 2.5), scan=SpeedScan(30.0, 40.0, 5.0))
    result = ride_limit(case.validate())
    assert result.outcome == CROSSED and 30.0 < result.ride_limiting_speed_kmh < 40.0
    assert result.value_at_limit == pytest.approx(2.5, abs=0.02)
    # The scan's values are the peaks of the runs at those speeds.
    system = case.vehicle.displacement_system()
    for speed_kmh, value in zip(result.speed_kmh, result.value, strict=True):
        record = obstacle_record(system, 0.3, speed_from_kmh(speed_kmh))
        assert value == pytest.approx(record.peak_m_s2 / STANDARD_GRAVITY, rel=1e-12)
    with pytest.raises(RideLimitError, match='random terrain'):
        ObstacleCase(criterion=Criterion('aw', 0.8)).validate()
