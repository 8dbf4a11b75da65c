"""Seat design for the ride limit (seat-opt ride-limit) against independent oracles.

* the optimum is at least as fast as every feasible seat of a dense grid over the bounds,
  each grid seat's limit computed with ``ride_limit`` directly and its seat travel with the
  comfort method's own spectral model (``ComfortProblem``, a second implementation);
* it keeps the limits (travel by that second implementation, sag by its closed form);
* a limit made tighter is binding: the optimum sits on it, and is slower for it.

Coarse settings throughout (128 spatial frequencies, a 30-120 km/h scan by 15 km/h, bisected
to 1 km/h, a small search) keep it quick; the physics does not depend on them.
"""
import math

import numpy as np
import pytest
from afv_mobility.ride_limits import (
    Criterion,
    RandomRoad,
    RandomRoadCase,
    SpeedScan,
    VehicleSpec,
    ride_limit,
)
from afv_mobility.ride_limits.seat_design import RideLimitSeatProblem, optimise_ride_limit
from afv_mobility.ride_limits.seat_settings import RideLimitRequest
from threadpoolctl import threadpool_limits

from afv_dynamics.model import load_preset
from afv_seat_opt.comfort_opt import ComfortProblem

PRESET, ROAD_CLASS = 'plausible', 'E'
COARSE = {'preset': PRESET, 'road_class': ROAD_CLASS, 'points': 128, 'lowest_kmh': 30.0,
          'highest_kmh': 120.0, 'step_kmh': 15.0, 'tolerance_kmh': 1.0, 'population': 4,
          'generations': 6}
SCAN = SpeedScan(30.0, 120.0, 15.0, 1.0)
GRID_POINTS = 9                 # per variable, log-spaced over the box


def sag_min_stiffness(limit_m: float) -> float:
    """Kp whose static sag (m_occupant + m_seat) g / Kp is the limit (closed form)."""
    p = load_preset(PRESET)
    return (p.occupant.total_mass + p.vehicle.seat_mass) * p.vehicle.gravity / limit_m


def limit_of(kp: float, cp: float):
    """The ride limit of one seat, by the pure ride_limit (the optimiser is not used)."""
    case = RandomRoadCase(vehicle=VehicleSpec(preset=PRESET, seat_stiffness=kp,
                                              seat_damping=cp),
                          road=RandomRoad.from_class(ROAD_CLASS),
                          criterion=Criterion('absorbed-power', 6.0), scan=SCAN, points=128)
    return ride_limit(case)


def travel_of(kp: float, cp: float, speed_kmh: float) -> float:
    """3 sigma seat travel by the comfort method's own random-road model (its n_freq grid is
    the same log grid of time frequencies).
    """
    problem = ComfortProblem(preset=PRESET, road='iso8608', road_class=ROAD_CLASS,
                             speeds_kmh=(speed_kmh,), n_freq=128)
    return problem.evaluate({**problem.nominal(), 'seat_stiffness': kp,
                             'seat_damping': cp})['travel']


@pytest.fixture(scope='module', autouse=True)
def one_blas_thread():
    """As the optimiser runs (28 x 28 products: BLAS threads only spin against each other)."""
    with threadpool_limits(limits=1, user_api='blas'):
        yield


@pytest.fixture(scope='module')
def optimum():
    return optimise_ride_limit(RideLimitRequest(**COARSE))


@pytest.fixture(scope='module')
def grid():
    """(Kp, Cp, limiting speed or None, travel at it) over the box, the sag bound folded in."""
    kp_low = sag_min_stiffness(COARSE.get('static_sag_limit_m', 0.075))
    rows = []
    for kp in np.geomspace(kp_low, 200000.0, GRID_POINTS):
        for cp in np.geomspace(50.0, 5000.0, GRID_POINTS):
            result = limit_of(float(kp), float(cp))
            speed = result.ride_limiting_speed_kmh
            rows.append((kp, cp, speed,
                         None if speed is None else travel_of(float(kp), float(cp), speed)))
    return rows


def test_the_optimum_beats_a_dense_grid_and_keeps_the_limits(optimum, grid):
    feasible = [speed for _, _, speed, travel in grid
                if speed is not None and travel <= 0.05]
    assert feasible, 'no feasible seat in the grid: the test would prove nothing'
    assert optimum['reached'] and optimum['feasible']
    assert optimum['ride_limiting_speed_kmh'] >= max(feasible)
    kp, cp = optimum['Kp'], optimum['Cp']
    assert (optimum['Ks'], optimum['Cs']) == (kp, cp)
    # Its speed is the pure ride_limit's for that seat, its limits hold by the oracles.
    again = limit_of(kp, cp)
    assert optimum['ride_limiting_speed_kmh'] == pytest.approx(again.ride_limiting_speed_kmh,
                                                               abs=1e-9)
    travel = travel_of(kp, cp, again.ride_limiting_speed_kmh)
    assert optimum['constraints']['travel_m'] == pytest.approx(travel, rel=1e-6)
    assert travel <= 0.05 * (1 + 1e-9)
    assert kp >= sag_min_stiffness(0.075)
    assert optimum['constraints']['static_sag_m'] == pytest.approx(
        sag_min_stiffness(0.075) * 0.075 / kp, rel=1e-12)
    # Before: the preset's seat, by ride_limit too; the optimum is faster.
    preset = load_preset(PRESET).vehicle.seat
    before = limit_of(preset.stiffness, preset.damping).ride_limiting_speed_kmh
    assert optimum['nominal']['ride_limiting_speed_kmh'] == pytest.approx(before, abs=1e-9)
    assert optimum['improvement_kmh'] == pytest.approx(
        optimum['ride_limiting_speed_kmh'] - before, abs=1e-9)
    assert optimum['improvement_kmh'] > 0


@pytest.mark.parametrize('changes, binding', [
    ({'static_sag_limit_m': 0.02}, 'static_sag'),
    ({'travel_limit_m': 0.02}, 'travel'),
])
def test_a_binding_limit_holds_the_optimum_on_it(optimum, changes, binding):
    tight = optimise_ride_limit(RideLimitRequest(**{**COARSE, **changes}))
    assert tight['feasible'] and tight['reached']
    kp, cp = tight['Kp'], tight['Cp']
    speed = limit_of(kp, cp).ride_limiting_speed_kmh
    assert tight['ride_limiting_speed_kmh'] == pytest.approx(speed, abs=1e-9)
    travel = travel_of(kp, cp, speed)
    if binding == 'static_sag':
        kp_min = sag_min_stiffness(0.02)
        # on the bound (the search resolves about 1 % of the log10 width of the box)
        assert kp_min <= kp <= kp_min * (200000.0 / kp_min) ** 0.01
        assert tight['active_bounds']['seat_stiffness'] == 'lower (static_sag_limit)'
        assert tight['constraints']['static_sag_m'] <= 0.02
        assert travel <= 0.05
    else:
        assert 0.97 * 0.02 <= travel <= 0.02 * (1 + 1e-9)
    # the limit costs speed: it binds
    assert speed < optimum['ride_limiting_speed_kmh'] - 1.0


def test_a_seat_that_never_reaches_the_limit_is_ranked_by_its_margin():
    """Above the scan every seat would tie; the score extrapolates by limit / largest value."""
    problem = RideLimitSeatProblem(RideLimitRequest(**{**COARSE, 'road_class': 'C'}))
    seat = problem.evaluate({'seat_stiffness': 20000.0, 'seat_damping': 800.0})
    assert seat['reached'] is False and seat['outcome'] == 'not_reached'
    assert seat['ride_limiting_speed_kmh'] is None and seat['riding_speed_kmh'] == 120.0
    largest = max(seat['scan']['value'])
    assert largest < 6.0
    assert seat['score_kmh'] == pytest.approx(120.0 * 6.0 / largest, rel=1e-12)
    assert math.isfinite(seat['constraints']['travel_m'])
