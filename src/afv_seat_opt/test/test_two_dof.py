"""2-dof occupant-seat model (Fig. 2) against closed forms and its own time response."""
import numpy as np
import pytest

from afv_seat_opt.errors import SeatOptError
from afv_seat_opt.two_dof import SeatModel2Dof, paper_track_base, paper_track_response

MS, MT, KS, KT = 61.0, 10.0, 49340.0, 90000.0


def fixed_points(ms, mt, ks, kt):
    """Damping-independent (invariant) points of |Xs/Xr| for the base-excited 2-dof model.

    Xs/Xr = Kt (Ks + j w Cs) / (R + j w Cs (Kt - (ms+mt) w^2)) with
    R = ms mt w^4 - (ms (Ks+Kt) + mt Ks) w^2 + Ks Kt. |H|^2 = Kt^2 (Ks^2 + w^2 Cs^2) /
    (R^2 + w^2 Cs^2 (Kt - M w^2)^2) is independent of Cs where Ks^2 (Kt - M w^2)^2 = R^2:
      R = +Ks (Kt - M w^2)  ->  w^2 = Kt/mt,              |H| = mt/ms
      R = -Ks (Kt - M w^2)  ->  ms mt w^4 - (2 Ks M + ms Kt) w^2 + 2 Ks Kt = 0,
                                |H| = Kt / |Kt - M w^2|.
    """
    total = ms + mt
    roots = np.roots([ms * mt, -(2 * ks * total + ms * kt), 2 * ks * kt])
    w2 = np.concatenate([[kt / mt], np.sort(roots.real)])
    value = np.concatenate([[mt / ms], kt / np.abs(kt - total * w2[1:])])
    return np.sqrt(w2) / (2 * np.pi), value


@pytest.mark.parametrize('ms, mt, ks, kt', [(MS, MT, KS, KT), (60.0, 8.0, 39472.0, 105935.0)])
def test_curves_of_any_damping_cross_at_the_invariant_points(ms, mt, ks, kt):
    f_fixed, value = fixed_points(ms, mt, ks, kt)
    for cs in (0.0, 300.0, 2475.0, 10000.0, 1e5):
        model = SeatModel2Dof(ms, mt, ks, cs, kt)
        np.testing.assert_allclose(model.transmissibility(f_fixed), value, rtol=1e-9)
    # and away from them the damping does matter
    f_other = 0.5 * (f_fixed[1] + f_fixed[2])
    t = [SeatModel2Dof(ms, mt, ks, cs, kt).transmissibility([f_other])[0] for cs in (300, 3000)]
    assert abs(t[0] - t[1]) > 0.05 * max(t)


def test_one_dof_limit_fixed_point_sqrt2_wn_with_unit_transmissibility():
    # Kt -> infinity: ms on Ks, Cs over a rigid base; fixed point w = sqrt(2 Ks / ms), |T| = 1
    f = np.sqrt(2 * KS / MS) / (2 * np.pi)
    for cs in (100.0, 1000.0, 5000.0):
        model = SeatModel2Dof(MS, MT, KS, cs, 1e13)
        assert model.transmissibility([f])[0] == pytest.approx(1.0, rel=1e-5)


def test_static_transmissibility_is_one_and_acceleration_is_minus_w2_displacement():
    model = SeatModel2Dof.paper_nominal()
    h = model.frequency_response([0.0, 3.0])
    assert abs(h['occupant.displacement'][0]) == pytest.approx(1.0)
    assert abs(h['seat.displacement'][0]) == pytest.approx(1.0)
    w2 = (2 * np.pi * 3.0) ** 2
    np.testing.assert_allclose(h['occupant.acceleration'][1], -w2 * h['occupant.displacement'][1])


@pytest.mark.parametrize('seat_damping', [0.0, 400.0])
def test_time_response_steady_state_matches_frequency_response(seat_damping):
    model = SeatModel2Dof(MS, MT, KS, 2475.0, KT, seat_damping)
    f0, fs = 4.0, 2000.0
    t = np.arange(0, 12.0, 1 / fs)
    w = 2 * np.pi * f0
    res = model.simulate(t, 0.01 * np.sin(w * t), 0.01 * w * np.cos(w * t))
    tail = t > 8.0
    for name in ('occupant.acceleration', 'seat.acceleration', 'cushion.deflection'):
        h = model.frequency_response([f0])[name][0]
        expected = 0.01 * np.abs(h) * np.sin(w * t[tail] + np.angle(h))
        np.testing.assert_allclose(res[name][tail], expected, atol=2e-3 * np.abs(expected).max())


def test_paper_track_base_is_two_cosine_waves_of_0_15_m():
    t = np.linspace(0, 1.5, 15001)
    z, v = paper_track_base(t, 40.0)
    assert z.max() == pytest.approx(0.15, rel=1e-6)
    assert z[t > 8.0 / (40 / 3.6) + 1e-6].max() == 0.0
    assert z[np.argmin(abs(t - 2.0 / (40 / 3.6)))] == pytest.approx(0.15, rel=1e-4)
    np.testing.assert_allclose(np.gradient(z, t), v, atol=0.01 * abs(v).max())


def test_paper_track_response_settles_back_to_rest():
    res = paper_track_response(SeatModel2Dof.paper_nominal())
    assert abs(res['occupant.displacement'][-1]) < 1e-4
    assert abs(res['seat.acceleration']).max() > 1.0


def test_invalid_parameters_name_the_field():
    with pytest.raises(SeatOptError, match='occupant_mass'):
        SeatModel2Dof(-61.0, MT, KS, 2475.0, KT)
    with pytest.raises(SeatOptError, match='cushion_damping'):
        SeatModel2Dof(MS, MT, KS, -1.0, KT)
    with pytest.raises(SeatOptError, match='body'):
        SeatModel2Dof.paper_nominal().transmissibility([1.0], body='head')
