"""Comfort optimisation of Kp, Cp on the 14-dof model."""
import numpy as np
import pytest

from afv_seat_opt.comfort_opt import ComfortProblem, optimise_comfort, road_response
from afv_seat_opt.errors import SeatOptError

BOUNDS = {'seat_stiffness': (5000.0, 200000.0), 'seat_damping': (50.0, 5000.0)}


def test_modal_road_response_equals_the_solve_per_frequency():
    from afv_dynamics.model.freqresp import road_frequency_response
    p = ComfortProblem(road='iso8608')
    model = p.model(p.nominal())
    f = np.geomspace(0.1, 40.0, 60)
    names = ['seat.acceleration', 'head.acceleration', 'seat_travel.displacement']
    np.testing.assert_allclose(road_response(model, f, p.lags(30.0), names),
                               road_frequency_response(model, f, p.lags(30.0), names),
                               rtol=1e-7, atol=1e-9)


def test_comfort_optimum_beats_nominal_respects_travel_and_a_grid():
    p = ComfortProblem(travel_limit=0.02)
    res = optimise_comfort(p, BOUNDS, seed=3, population=6, generations=8)
    assert res['feasible'] and res['figures']['travel'] <= 0.02 * (1 + 1e-9)
    assert res['objective'] < res['nominal']['figures']['weighted_rms']
    assert res['improvement_percent'] == pytest.approx(
        100 * (1 - res['objective'] / res['nominal']['figures']['weighted_rms']))
    assert res['road'] == 'paper-track' and res['speed_kmh'] == 40.0
    assert res['preset'] == 'plausible'
    # independent check: a 7 x 7 log grid over the same bounds, feasible points only
    best_grid = np.inf
    for kp in np.geomspace(*BOUNDS['seat_stiffness'], 7):
        for cp in np.geomspace(*BOUNDS['seat_damping'], 7):
            e = p.evaluate({**p.nominal(), 'seat_stiffness': kp, 'seat_damping': cp})
            if e['travel'] <= 0.02:
                best_grid = min(best_grid, e['weighted_rms'])
    assert res['objective'] <= best_grid * 1.001


def test_random_road_result_states_its_road_and_speeds():
    p = ComfortProblem(road='iso8608', road_class='D', speeds_kmh=(30.0, 50.0))
    nominal = p.evaluate(p.nominal())
    softer = p.evaluate({**p.nominal(), 'seat_stiffness': 20000.0, 'seat_damping': 800.0})
    assert softer['weighted_rms'] < nominal['weighted_rms']
    assert len(nominal['weighted_rms_per_speed']) == 2
    assert p.describe()['road_class'] == 'D'


@pytest.mark.parametrize('kwargs, field', [({'road': 'moon'}, 'road'),
                                           ({'location': 'foot'}, 'location'),
                                           ({'travel_limit': -1.0}, 'travel_limit')])
def test_bad_problem_names_the_field(kwargs, field):
    with pytest.raises(SeatOptError, match=field):
        ComfortProblem(**kwargs)


def test_reversed_bounds_name_the_variable():
    with pytest.raises(SeatOptError, match='seat_damping'):
        optimise_comfort(ComfortProblem(), {'seat_damping': (5000.0, 50.0)})
