"""Comfort optimisation of Kp, Cp on the 14-dof model."""
import numpy as np
import pytest

from afv_interfaces.specs import SpecError
from afv_seat_opt.comfort_opt import ComfortProblem, optimise_comfort, road_response
from afv_seat_opt.errors import SeatOptError

BOUNDS = {'seat_stiffness': (5000.0, 200000.0), 'seat_damping': (50.0, 5000.0)}


def box(bounds):
    """Bounds by design variable as the request's settings."""
    names = {'seat_stiffness': 'seat_stiffness_bounds_n_per_m',
             'seat_damping': 'seat_damping_bounds_n_s_per_m'}
    return {names[k]: v for k, v in bounds.items()}
#: plausible.yaml by hand: occupant head 4.17 + upper torso 15.0 + lower torso 5.5 +
#: thigh/pelvis 36.0 kg on the cushion (Kth 49340 N/m), plus the seat 10.0 kg on the seat
#: suspension (Kp 90000 N/m); g = 9.81 m/s^2.
OCCUPANT, SEAT, G = 4.17 + 15.0 + 5.5 + 36.0, 10.0, 9.81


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
    p = ComfortProblem(travel_limit_m=0.02, seed=3, population=6, generations=8, **box(BOUNDS))
    res = optimise_comfort(p)
    assert res['feasible'] and res['figures']['travel'] <= 0.02 * (1 + 1e-9)
    assert res['objective'] < res['nominal']['figures']['weighted_rms_m_s2']
    assert res['improvement_percent'] == pytest.approx(
        100 * (1 - res['objective'] / res['nominal']['figures']['weighted_rms_m_s2']))
    assert res['road'] == 'paper-track' and res['speed_kmh'] == 40.0
    assert res['preset'] == 'plausible'
    # independent check: a 7 x 7 log grid over the same bounds, feasible points only
    # (travel and the default 0.075 m static sag of the seat suspension, by hand)
    best_grid = np.inf
    for kp in np.geomspace(*BOUNDS['seat_stiffness'], 7):
        for cp in np.geomspace(*BOUNDS['seat_damping'], 7):
            e = p.evaluate({**p.nominal(), 'seat_stiffness': kp, 'seat_damping': cp})
            if e['travel'] <= 0.02 and (OCCUPANT + SEAT) * G / kp <= 0.075:
                best_grid = min(best_grid, e['weighted_rms_m_s2'])
    assert res['objective'] <= best_grid * 1.001


def test_random_road_result_states_its_road_and_speeds():
    p = ComfortProblem(road='iso8608', road_class='D', speeds_kmh=(30.0, 50.0))
    nominal = p.evaluate(p.nominal())
    softer = p.evaluate({**p.nominal(), 'seat_stiffness': 20000.0, 'seat_damping': 800.0})
    assert softer['weighted_rms_m_s2'] < nominal['weighted_rms_m_s2']
    assert len(nominal['weighted_rms_per_speed_m_s2']) == 2
    assert p.describe()['road_class'] == 'D'


@pytest.mark.parametrize('kwargs, field', [({'road': 'moon'}, 'road'),
                                           ({'location': 'foot'}, 'location'),
                                           ({'travel_limit_m': -1.0}, 'travel_limit_m'),
                                           ({'static_sag_limit_m': -0.01}, 'static_sag_limit_m'),
                                           ({'variables': ('seat_mass',)}, 'variables'),
                                           ({'speeds_kmh': ()}, 'speeds_kmh')])
def test_bad_problem_names_the_field(kwargs, field):
    with pytest.raises(SpecError, match=field):
        ComfortProblem(**kwargs)


def test_reversed_bounds_name_the_variable():
    with pytest.raises(SpecError, match='seat_damping_bounds_n_s_per_m: lower bound 5000'):
        ComfortProblem(seat_damping_bounds_n_s_per_m=(5000.0, 50.0))


def test_static_sag_limit_keeps_the_optimum_usable():
    """Default limit 0.075 m: Kp >= (m_occupant + m_seat) g / 0.075 from the preset's masses
    and g by hand; the unlimited optimum sits on the soft end of the box (below), so the
    limit is active and the optimum is on the derived bound.
    """
    res = optimise_comfort(ComfortProblem(seed=3, population=6, generations=8, **box(BOUNDS)))
    kp_min = (OCCUPANT + SEAT) * G / 0.075                              # 9243.64 N/m
    kp, cp = res['seat_stiffness'], res['seat_damping']
    assert kp >= kp_min * (1 - 1e-12)
    assert (OCCUPANT + SEAT) * G / kp <= 0.075 * (1 + 1e-12)
    assert res['static_sag_limit_m'] == 0.075 and res['feasible']
    assert res['static_sag_m']['seat_suspension'] == pytest.approx((OCCUPANT + SEAT) * G / kp,
                                                                   rel=1e-12)
    assert res['static_sag_m']['cushion'] == pytest.approx(OCCUPANT * G / 49340.0, rel=1e-12)
    assert res['nominal']['static_sag_m']['seat_suspension'] == pytest.approx(
        (OCCUPANT + SEAT) * G / 90000.0, rel=1e-12)
    assert res['bounds']['seat_stiffness'][0] == pytest.approx(kp_min, rel=1e-12)
    assert res['bounds_info']['seat_stiffness_lower_bound'] == 'static_sag_limit'
    assert res['bounds_info']['user']['seat_stiffness'] == list(BOUNDS['seat_stiffness'])
    assert kp == pytest.approx(kp_min, rel=1e-6)
    assert res['active_bounds'] == {'seat_stiffness': 'lower (static_sag_limit)',
                                    'seat_damping': None}
    # the bound is binding: the same Cp on a stiffer seat is worse (independent evaluation)
    p = ComfortProblem()
    stiffer = p.evaluate({**p.nominal(), 'seat_stiffness': 1.05 * kp, 'seat_damping': cp})
    assert stiffer['weighted_rms_m_s2'] > res['objective']
    # headline Ks, Cs = the seat suspension; the cushion is the preset's, not optimised
    assert (res['Ks'], res['Cs'], res['Kp'], res['Cp']) == (kp, cp, kp, cp)
    assert (res['cushion_stiffness'], res['cushion_damping']) == (49340.0, 2475.0)


def test_static_sag_limit_is_exactly_a_lower_bound_on_kp():
    """Limit L == no limit with the user's lower bound of Kp raised to (m_occ + m_seat) g / L
    by hand (same seed, same box: same search).
    """
    limit = 0.1
    budget = {'seed': 4, 'population': 4, 'generations': 4}
    by_limit = optimise_comfort(ComfortProblem(static_sag_limit_m=limit, **box(BOUNDS),
                                               **budget))
    raised = {**BOUNDS, 'seat_stiffness': ((OCCUPANT + SEAT) * G / limit, 200000.0)}
    by_bound = optimise_comfort(ComfortProblem(static_sag_limit_m=0.0, **box(raised),
                                               **budget))
    for key in ('seat_stiffness', 'seat_damping', 'objective'):
        assert by_limit[key] == pytest.approx(by_bound[key], rel=1e-9), key
    assert by_limit['bounds_info']['seat_stiffness_lower_bound'] == 'static_sag_limit'
    assert by_bound['bounds_info']['seat_stiffness_lower_bound'] == 'user'


def test_static_sag_limit_zero_gives_the_old_unlimited_optimum():
    """Disabled: the optimum goes back to the soft end of the user's box (Kp = 5000 N/m,
    the reviewer's finding) with a sag far past 0.075 m, by hand.
    """
    res = optimise_comfort(ComfortProblem(static_sag_limit_m=0.0, seed=3, population=6,
                                          generations=8, **box(BOUNDS)))
    assert res['seat_stiffness'] == pytest.approx(5000.0, rel=1e-6)
    assert (OCCUPANT + SEAT) * G / res['seat_stiffness'] == pytest.approx(0.13865, rel=1e-4)
    assert res['static_sag_m']['seat_suspension'] > 0.075
    assert res['bounds']['seat_stiffness'] == [5000.0, 200000.0]
    assert res['bounds_info']['seat_stiffness_lower_bound'] == 'user'
    assert res['active_bounds']['seat_stiffness'] == 'lower (user)'
    assert res['static_sag_limit_m'] == 0.0 and res['feasible']


def test_a_stiffer_user_bound_wins_over_the_sag_bound():
    from afv_seat_opt.comfort_opt import _effective_bounds
    search, info = _effective_bounds(ComfortProblem(
        seat_stiffness_bounds_n_per_m=(20000.0, 200000.0)))
    assert search['seat_stiffness'] == (20000.0, 200000.0)
    assert info['seat_stiffness_lower_bound'] == 'user'
    assert info['static_sag_min_seat_stiffness'] == pytest.approx((OCCUPANT + SEAT) * G / 0.075)


@pytest.mark.parametrize('kwargs', [
    {'bounds': {'seat_stiffness': (5000.0, 9000.0)}},              # 9243.6 N/m needed
    {'variables': ('seat_damping',), 'limit': 0.005},              # fixed Kp 90000 sags 7.7 mm
])
def test_an_unreachable_sag_limit_is_refused_naming_it(kwargs):
    p = ComfortProblem(static_sag_limit_m=kwargs.get('limit', 0.075),
                       variables=kwargs.get('variables', ('seat_stiffness', 'seat_damping')),
                       **box(kwargs.get('bounds', {})))
    with pytest.raises(SeatOptError, match='static_sag_limit_m'):
        optimise_comfort(p)
