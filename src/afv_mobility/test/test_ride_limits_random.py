"""Random-terrain ride limits against closed forms and against time-domain runs."""
from dataclasses import dataclass

import numpy as np
import pytest
from afv_mobility.ride_limits import (
    CROSSED,
    Criterion,
    RandomRoad,
    RandomRoadCase,
    SpeedScan,
    VehicleSpec,
    find_limit,
    random_road_figures,
    ride_limit,
)
from scipy import linalg, signal

from afv_dynamics.comfort import (
    absorbed_power_response,
    absorbed_power_sos,
    weighting_response,
    weighting_sos,
)
from afv_dynamics.model import simulate
from afv_terrain.profiles import Iso8608Road, band_rms
from afv_terrain.wheels import sample_wheel_inputs, speed_from_kmh

N0 = 0.1            # ISO 8608 reference spatial frequency, cycles/m
FOOT = 0.3048


@dataclass(frozen=True)
class QuarterModel:
    """One mass on a spring and damper to the road: x'' = w^2 (a - x) + 2 z w (a' - x')."""

    frequency_hz: float = 1.5
    damping_ratio: float = 0.3

    def seat_response(self, freq_hz, speed_m_s):
        s = 2j * np.pi * np.asarray(freq_hz, dtype=float)
        w, z = 2 * np.pi * self.frequency_hz, self.damping_ratio
        return s * s * (2 * z * w * s + w * w) / (s * s + 2 * z * w * s + w * w)

    def velocity_transfer(self):
        """Mass acceleration per road velocity: s (2 z w s + w^2) / (s^2 + 2 z w s + w^2)."""
        w, z = 2 * np.pi * self.frequency_hz, self.damping_ratio
        return np.polymul([1.0, 0.0], [2 * z * w, w * w]), np.array([1.0, 2 * z * w, w * w])

    def describe(self):
        return {'model': 'quarter', 'frequency_hz': self.frequency_hz}


def h2_norm_squared(numerator, denominator):
    """(1/2 pi) integral |G(j w)|^2 dw of a strictly proper G, by a Lyapunov equation."""
    a, b, c, d = signal.tf2ss(numerator, denominator)
    assert np.allclose(d, 0.0)
    gramian = linalg.solve_continuous_lyapunov(a, -b @ b.T)
    return float((c @ gramian @ c.T)[0, 0])


def absorbed_power_filter():
    """H(s) = 14.5 s (s + 44) / ((s + 63)(s^2 + 24 s + 750)) per ft/s^2 (the reference)."""
    return (np.polymul([14.5 / FOOT, 0.0], [1.0, 44.0]),
            np.polymul([1.0, 63.0], [1.0, 24.0, 750.0]))


def wk_filter():
    """ISO 2631-1 Wk from its analogue sections (the reference README, section 1.1)."""
    w1, w2, w3, w4, w5, w6 = 2 * np.pi * np.array([0.4, 100.0, 12.5, 12.5, 2.37, 3.35])
    q4, q5, q6 = 0.63, 0.91, 0.91
    numerator = np.polymul(np.polymul([1.0, 0.0, 0.0], [w2 * w2]),
                           np.polymul(np.array([1.0 / w3, 1.0]) * w4 * w4,
                                      [1.0, w5 / q5, w5 * w5]))
    denominator = np.polymul(np.polymul([1.0, np.sqrt(2) * w1, w1 * w1],
                                        [1.0, np.sqrt(2) * w2, w2 * w2]),
                             np.polymul([1.0, w4 / q4, w4 * w4], [1.0, w6 / q6, w6 * w6]))
    return numerator, denominator


def white_velocity_slope(gd0, weighting):
    """Mean square per unit speed (per m/s) of the weighted seat acceleration on a w = 2 road.

    In time frequency Gd(f / V) / V = Gd(n0) n0^2 V / f^2, so the road velocity has the flat
    one-sided PSD S_v = 4 pi^2 Gd(n0) n0^2 V, and a strictly proper G driven by it has the
    mean square S_v / 2 ||G||_2^2 = 2 pi^2 Gd(n0) n0^2 ||G||_2^2 V.
    """
    hv_num, hv_den = QuarterModel().velocity_transfer()
    num, den = weighting
    return 2 * np.pi ** 2 * gd0 * N0 ** 2 * h2_norm_squared(np.polymul(num, hv_num),
                                                            np.polymul(den, hv_den))


def test_wk_reference_sections_match_the_package():
    """The oracle's Wk is the package's Wk (so the closed form below tests the limit code)."""
    freq = np.array([0.5, 1.0, 6.3, 16.0, 80.0])
    num, den = wk_filter()
    np.testing.assert_allclose(np.abs(signal.freqs(num, den, 2 * np.pi * freq)[1]),
                               np.abs(weighting_response('Wk', freq)), rtol=1e-9)


@pytest.mark.parametrize('criterion, gd0, weighting', [
    (Criterion('absorbed-power', 6.0), 1024e-6, absorbed_power_filter()),
    (Criterion('aw', 0.8), 256e-6, wk_filter()),
])
def test_quarter_model_limit_matches_the_closed_form(criterion, gd0, weighting):
    """Through the same code path as the vehicle: P and a_w^2 grow like V; V_lim closed.

    The band is widened (1e-5..1e4 cycles/m) so that the infinite-band closed form applies:
    the tail beyond n2 V, where K(f) |H_v|^2 ~ 1/f^2, is < 1e-4 of the power.
    """
    slope = white_velocity_slope(gd0, weighting)                   # per m/s
    road = RandomRoad(gd0, band=(1e-5, 1e4))
    quarter = QuarterModel()
    for speed_kmh in (10.0, 40.0):
        figures = random_road_figures(quarter, road, speed_kmh, points=20000)
        value = figures.value(criterion)
        mean_square = value if criterion.name == 'absorbed-power' else value ** 2
        assert mean_square == pytest.approx(slope * speed_kmh / 3.6, rel=2e-4)
    exact_kmh = (criterion.limit if criterion.name == 'absorbed-power'
                 else criterion.limit ** 2) / slope * 3.6
    assert 10 < exact_kmh < 100
    case = RandomRoadCase(vehicle=quarter, road=road, criterion=criterion,
                          scan=SpeedScan(5.0, 120.0, 5.0), points=20000)
    result = ride_limit(case)
    assert result.outcome == CROSSED
    assert abs(result.ride_limiting_speed_kmh - exact_kmh) <= 0.1
    assert result.value_at_limit == pytest.approx(criterion.limit, rel=1e-3)


def test_rms_elevation_and_class_roads():
    road = RandomRoad.from_class('D')
    assert road.displacement_psd_n0 == pytest.approx(1024e-6)
    # sigma^2 = Gd(n0) n0^2 (1/n1 - 1/n2) for w = 2: class D is 30.5 mm (1.20 in).
    assert road.rms_elevation_m == pytest.approx(
        np.sqrt(1024e-6 * N0 ** 2 * (1 / 0.011 - 1 / 2.83)), rel=1e-12)
    assert road.describe()['rms_elevation_in'] == pytest.approx(1.20, abs=0.005)
    inch = RandomRoad.from_rms(0.0254)
    assert inch.rms_elevation_m == pytest.approx(0.0254, rel=1e-12)
    assert band_rms(inch.displacement_psd_n0) == pytest.approx(0.0254, rel=1e-12)


@pytest.mark.parametrize('preset', ['paper', 'plausible'])
def test_the_frequency_grid_is_fine_enough(preset):
    vehicle, road = VehicleSpec(preset), RandomRoad.from_class('C')
    for speed_kmh in (8.0, 70.0):
        coarse = random_road_figures(vehicle, road, speed_kmh)
        fine = random_road_figures(vehicle, road, speed_kmh, points=16000)
        assert coarse.absorbed_power_w == pytest.approx(fine.absorbed_power_w, rel=1e-4)
        assert coarse.weighted_rms_m_s2 == pytest.approx(fine.weighted_rms_m_s2, rel=1e-4)


def time_domain_figures(vehicle, road, speed_kmh, fs=1000.0, settle_s=15.0):
    """Absorbed power and a_w of a batch run over one whole period of a synthesised road."""
    model = vehicle.model()
    speed = speed_from_kmh(speed_kmh)
    period = round(road.length / speed * fs)               # samples in one road period
    head = round(settle_s * fs)
    inputs = sample_wheel_inputs(road, model.params.vehicle.wheel_positions, speed,
                                 (head + period - 1) / fs, fs)
    accel = simulate(model, inputs.time, inputs.displacement,
                     inputs.velocity).output('seat.acceleration')
    tail = slice(accel.size - period, accel.size)
    power = signal.sosfilt(absorbed_power_sos(fs), accel)[tail]
    weighted = signal.sosfilt(weighting_sos('Wk', fs), accel)[tail]
    return float(np.mean(power ** 2)), float(np.sqrt(np.mean(weighted ** 2))), period / fs


def statistical_tolerance(figures, gain, duration_s):
    """Relative error eps = sqrt(integral S^2 df / (T (integral S df)^2)), S the output PSD.

    The relative standard error of a mean square measured over T s of a stationary Gaussian
    signal with PSD S (Bendat & Piersol; 1/sqrt(B T) for an ideal band B).
    """
    freq = figures.frequency_hz
    psd = np.abs(gain(freq)) ** 2 * figures.acceleration_psd
    return float(np.sqrt(np.trapezoid(psd ** 2, freq)
                         / (duration_s * np.trapezoid(psd, freq) ** 2)))


@pytest.mark.parametrize('speed_kmh', [25.0, 60.0])
def test_frequency_domain_figures_match_time_domain_runs(speed_kmh):
    """The batch model on a synthesised ISO 8608 class D road (afv_terrain's iso8608).

    Tolerance: 3 eps, eps the statistical standard error of a mean square over the record
    length (:func:`statistical_tolerance`, 6 % and 12 % here). The record holds exactly one
    period of the 300 m road, over which this synthesis (deterministic line amplitudes,
    random phases) has no sampling variance at all: the time domain must also equal the
    frequency domain's sum over the road's own spectral lines, to the FOH and bilinear
    discretisation at 1 kHz (0.5 %), whatever the seed.
    """
    vehicle = VehicleSpec('plausible')
    road_class = 'D'
    figures = random_road_figures(vehicle, RandomRoad.from_class(road_class), speed_kmh)
    speed = speed_from_kmh(speed_kmh)
    for seed in (3, 4):
        road = Iso8608Road(road_class, seed=seed, length=300.0)
        power, weighted_rms, duration = time_domain_figures(vehicle, road, speed_kmh)
        eps_power = statistical_tolerance(figures, absorbed_power_response, duration)
        eps_wk = statistical_tolerance(figures, lambda f: weighting_response('Wk', f), duration)
        assert power == pytest.approx(figures.absorbed_power_w, rel=3 * eps_power)
        assert weighted_rms ** 2 == pytest.approx(figures.weighted_rms_m_s2 ** 2,
                                                  rel=3 * eps_wk)
        # The same road's spectral lines, in the frequency domain (no record).
        lines = road.frequencies * speed
        mean_square = (np.abs(vehicle.seat_response(lines, speed)) ** 2
                       * road.amplitudes ** 2 / 2)
        line_power = np.sum(np.abs(absorbed_power_response(lines)) ** 2 * mean_square)
        line_wk = np.sum(np.abs(weighting_response('Wk', lines)) ** 2 * mean_square)
        assert power == pytest.approx(line_power, rel=5e-3)
        assert weighted_rms ** 2 == pytest.approx(line_wk, rel=5e-3)


def test_limiting_speed_matches_a_time_domain_scan():
    """The whole scan with time-domain runs as the criterion: the same limiting speed."""
    vehicle, road_class = VehicleSpec('plausible'), 'E'
    scan = SpeedScan(60.0, 80.0, 10.0)
    case = RandomRoadCase(vehicle=vehicle, road=RandomRoad.from_class(road_class), scan=scan)
    frequency_domain = ride_limit(case)
    assert frequency_domain.reached
    road = Iso8608Road(road_class, seed=5, length=300.0)
    time_domain = find_limit(lambda v: time_domain_figures(vehicle, road, v)[0],
                             case.criterion, scan)
    assert time_domain.reached
    assert time_domain.ride_limiting_speed_kmh == pytest.approx(
        frequency_domain.ride_limiting_speed_kmh, abs=0.2)
