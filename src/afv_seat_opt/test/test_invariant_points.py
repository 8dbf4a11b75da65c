"""Invariant Points Theory methods 1 and 2 against hand calculation and an independent minimiser."""
import math

import numpy as np
import pytest
from scipy import optimize

from afv_interfaces.specs import SpecError
from afv_seat_opt.errors import SeatOptError
from afv_seat_opt.invariant_points import (
    PAPER_BOUNDS,
    VARIABLES,
    method1,
    method1_both,
    method2_objective,
    method2_optimise,
    method2_terms,
)

# ---------------------------------------------------------------- method 1


def test_method1_reproduces_the_papers_numbers_with_the_corrected_denominator():
    r = method1(61.0, 10.0, 90000.0)
    assert r.Ks == pytest.approx(10890.70, abs=0.005)
    assert r.Cs == pytest.approx(806.94, abs=0.005)
    assert round(r.Ks) == 10891       # section 4.4.1 prints Ks' = 10891 N/m


def test_method1_as_printed_is_reported_and_differs():
    both = method1_both(61.0, 10.0, 90000.0)
    # eq 17 as printed: sqrt(Kt ms^3 mt (ms + 2 mt) / (ms mt)^4), by hand
    assert both['as-printed'].Cs == pytest.approx(
        math.sqrt(90000 * 61 ** 3 * 10 * 81 / 610 ** 4), rel=1e-12)
    assert both['as-printed'].Cs == pytest.approx(10.932, abs=1e-3)
    assert both['as-printed'].Ks == both['corrected'].Ks


def test_method1_point_zeroes_Y1_and_Y4_of_method2():
    r = method1(61.0, 10.0, 90000.0)
    y1, y2, y3, y4 = method2_terms(61.0, 10.0, r.Cs, r.Ks, 90000.0)
    assert abs(y1) < 1e-6 * abs(y2) and abs(y4) < 1e-9 * 90000 * 61 * 10


@pytest.mark.parametrize('args, field', [((-61, 10, 9e4), 'ms'), ((61, 0, 9e4), 'mt'),
                                         ((61, 10, float('nan')), 'Kt')])
def test_method1_rejects_bad_inputs(args, field):
    with pytest.raises(SeatOptError, match=field):
        method1(*args)


# ---------------------------------------------------------------- method 2 objective


def test_objective_at_the_papers_point_is_2_85e39():
    assert method2_objective(61.0, 8.0, 1980.0, 39473.0, 72000.0) == pytest.approx(2.85e39,
                                                                                  rel=1e-2)


def test_objective_at_the_nominal_point_by_hand():
    # eqs 19-22 with ms=61, mt=10, Cs=2475, Ks=49340, Kt=90000 (M = 71), typed out
    y1 = 2475 ** 2 * 90000 + 49340 * (-90000 * 61 + 49340 * 10)
    y2 = 2475 ** 2 * 90000 * (61 + 20) + 2 * 49340 * 10 * (-90000 * 61 + 49340 * 10)
    y3 = (-2 * 49340 ** 2 * 71 * (-90000 * 61 * 10 + 49340 * 71 ** 2)
          + 2475 ** 2 * 90000 * (-2 * 49340 * 71 ** 2 + 90000 * 61 * 71))
    y4 = -90000 * 61 * 10 + 49340 * 71 ** 2
    expected = float(y1 ** 2 + y2 ** 2 + y3 ** 2 + y4 ** 2)    # exact integers
    assert method2_objective(61.0, 10.0, 2475.0, 49340.0, 90000.0) == pytest.approx(
        expected, rel=1e-12)
    weighted = float(2 * y1 ** 2 + 0 * y2 ** 2 + 3 * y3 ** 2 + y4 ** 2)
    assert method2_objective(61.0, 10.0, 2475.0, 49340.0, 90000.0,
                             weights=(2, 0, 3, 1)) == pytest.approx(weighted, rel=1e-12)


# ---------------------------------------------------------------- method 2 minimiser

def _reduced_log_f(ms, mt, ks, kt):
    """Min over Cs of log10 F, in closed form: Y1..Y3 are linear in u = Cs^2, Y4 does not
    depend on it, so F(u) is a quadratic in u minimised at u* = -sum a_i c_i / sum c_i^2
    (clipped to the Cs bounds). Independent of the optimiser under test.
    """
    y0 = np.array(method2_terms(ms, mt, 0.0, ks, kt))
    c = np.array(method2_terms(ms, mt, 1.0, ks, kt)) - y0
    lo, hi = PAPER_BOUNDS['Cs']
    u = np.clip(-(y0 * c).sum(0) / (c * c).sum(0), lo ** 2, hi ** 2)
    return np.log10(method2_objective(ms, mt, np.sqrt(u), ks, kt)), np.sqrt(u)


@pytest.fixture(scope='module')
def oracle_minimum():
    keys = ('ms', 'mt', 'Ks', 'Kt')
    grids = np.meshgrid(*[np.linspace(*PAPER_BOUNDS[k], 25) for k in keys], indexing='ij')
    logf, _ = _reduced_log_f(*grids)
    box = [PAPER_BOUNDS[k] for k in keys]
    best = None
    for flat in np.argsort(logf, axis=None)[:5]:     # polish the five best grid points
        x0 = [g.flat[flat] for g in grids]
        r = optimize.minimize(lambda x: _reduced_log_f(*x)[0], x0, method='Nelder-Mead',
                              bounds=box, options={'xatol': 1e-9, 'fatol': 1e-13,
                                                   'maxiter': 20000})
        if best is None or r.fun < best.fun:
            best = r
    point = dict(zip(keys, best.x, strict=True))
    point['Cs'] = float(_reduced_log_f(*best.x)[1])
    return point, float(best.fun)


@pytest.fixture(scope='module')
def ga_results():
    return [method2_optimise(seed=seed) for seed in (1, 2, 3)]


def test_ga_finds_the_minimum_within_the_eq23_bounds(oracle_minimum, ga_results):
    point, logf = oracle_minimum
    assert logf < 27.0     # far below the paper's 39.46 (ERRATA 10)
    for res in ga_results:
        assert res.log10_objective == pytest.approx(logf, abs=1e-6)
        for k in VARIABLES:
            assert res.point[k] == pytest.approx(point[k], rel=1e-4), k
            assert PAPER_BOUNDS[k][0] <= res.point[k] <= PAPER_BOUNDS[k][1]


def test_ga_result_is_stable_across_seeds_and_keeps_its_history(ga_results):
    for res in ga_results:
        assert res.seed in (1, 2, 3)
        assert res.objective == pytest.approx(ga_results[0].objective, rel=1e-6)
        best = [row[2] for row in res.history]
        assert len(best) == res.n_generations
        assert all(b2 <= b1 + 1e-12 for b1, b2 in zip(best, best[1:], strict=False))
        assert res.log10_objective <= best[-1] + 1e-12
        assert res.n_generations <= 5000


def test_same_seed_gives_the_same_answer():
    a = method2_optimise(seed=7, generations=15, polish=False)
    b = method2_optimise(seed=7, generations=15, polish=False)
    assert a.point == b.point and a.history == b.history


def test_differential_evolution_agrees(oracle_minimum):
    res = method2_optimise(seed=5, algorithm='de', generations=200)
    assert res.log10_objective == pytest.approx(oracle_minimum[1], abs=1e-5)


@pytest.mark.parametrize('kwargs, field', [
    ({'cushion_stiffness_bounds_n_per_m': (59208.0, 39472.0)},
     'cushion_stiffness_bounds_n_per_m: lower bound 59208 is above upper bound 39472'),
    ({'occupant_mass_bounds_kg': (-1.0, 62.0)}, 'occupant_mass_bounds_kg'),
    ({'Xs_bounds': (1.0, 2.0)}, "unknown setting.*'Xs_bounds'"),
    ({'weights': (1, 1, 1)}, 'weights'),
    ({'weights': (1, -1, 1, 1)}, 'weights'),
    ({'weights': (0, 0, 0, 0)}, 'weights: at least one of b1..b4'),
    ({'algorithm': 'pso'}, 'algorithm'),
])
def test_method2_rejects_bad_requests(kwargs, field):
    with pytest.raises(SpecError, match=field):
        method2_optimise(**kwargs)
