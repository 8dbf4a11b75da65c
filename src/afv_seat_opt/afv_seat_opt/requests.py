"""One request -> one JSON-ready answer: shared by the CLI and the optimiser node.

A request is a flat dict (every key optional except ``method``):

* ``method``: 'invariant-closed-form' (method 1), 'invariant-ga' (method 2) or 'comfort'.
* method 1: ``ms``, ``mt`` (kg), ``Kt`` (N/m); both eq-17 formulas are reported, ``formula``
  ('corrected', default, or 'as-printed', ERRATA 1) picks the headline Ks, Cs.
* method 2: ``bounds`` {ms, mt, Cs, Ks, Kt: [low, high]} (eq 23 default), ``weights``
  [b1..b4], ``seed``, ``algorithm`` ('ga' | 'de'), ``population``, ``generations``,
  ``tolerance``, ``restarts``.
* both invariant methods, the before/after run of the 2-dof model (Figs 8(a)/9): ``base``
  ('track': the road applied directly to the 2-dof base as the paper did, default;
  'floor': the chassis floor under the seat from the 14-dof model of ``preset``, see
  :mod:`afv_seat_opt.floor_base`), ``road`` ('paper-track' | 'iso8608'), ``speed_kmh``,
  ``road_class``, ``road_seed``, ``duration`` (s), ``rate`` (Hz).
* comfort: ``preset``, ``road`` ('paper-track' | 'iso8608'), ``speed_kmh``, ``speeds_kmh``,
  ``road_class``, ``location`` ('seat' | 'head'), ``travel_limit`` (m, dynamic
  seat-to-floor stroke), ``static_sag_limit`` (m, static sag (m_occupant + m_seat) g / Kp of
  the seat suspension; default 0.075, an engineering default; 0 disables), ``variables``,
  ``bounds`` {seat_stiffness, seat_damping, cushion_stiffness, cushion_damping: [low, high]},
  ``seed``, ``population``, ``generations``, ``pareto`` (bool). No ``base``: the comfort
  method runs the 14-dof model itself.

The answer always carries ``Ks``, ``Cs`` (N/m, N s/m), ``objective``, and the before/after
comparison: ``road``, ``speed_kmh``, ``preset`` (None for the track base, which uses no
14-dof preset), ``improvement_percent`` (Wk-weighted r.m.s. of the seat acceleration, or of
the comfort location, over the nominal seat; positive = better) and ``before_after`` (peak,
r.m.s. and Wk-weighted r.m.s. of nominal and optimised, improvement of each in percent).
For the invariant methods Ks, Cs are the 2-dof thigh/pelvis-to-seat values, i.e. the
*cushion* (Kth, Cth, ERRATA 11), also given as ``cushion_stiffness``/``cushion_damping``; no
``seat_stiffness`` key is set so that the dynamics node does not mistake them for the seat
suspension. For the comfort method Ks, Cs are the optimised *seat suspension* Kp, Cp, equal
to ``seat_stiffness``/``seat_damping`` and ``Kp``/``Cp``; the cushion Kth, Cth are
``cushion_stiffness``/``cushion_damping`` (the nominal ones unless the cushion was
optimised). The comfort answer also carries ``static_sag_m`` (seat suspension, cushion,
total; nominal under ``nominal``), ``bounds`` (the search box), ``bounds_info`` (which
lower bound of Kp is in force: 'user' or 'static_sag_limit') and ``active_bounds``.

``run_request(request, series)`` fills the dict ``series`` (if given) with the curves of
the before/after plot (see :func:`afv_seat_opt.report.series_png`).
"""
from __future__ import annotations

import json
from typing import Any

from afv_dynamics.jsonable import jsonable
from afv_seat_opt.errors import SeatOptError, check_nonnegative, check_positive

METHODS = ('invariant-closed-form', 'invariant-ga', 'comfort')


def run_request(request: dict[str, Any], series: dict[str, Any] | None = None) -> dict[str, Any]:
    """Validate and run ``request``; raises :class:`SeatOptError` with the field named.

    ``series``: an optional dict, filled with the before/after curves for a plot."""
    if not isinstance(request, dict):
        raise SeatOptError(f'request: expected a mapping, got {type(request).__name__}')
    method = request.get('method')
    if method not in METHODS:
        raise SeatOptError(f'method: expected one of {METHODS}, got {method!r}')
    if method == 'invariant-closed-form':
        return _method1(request, series)
    if method == 'invariant-ga':
        return _method2(request, series)
    return _comfort(request, series)


def _base(req: dict[str, Any]):
    """The 2-dof base motion of an invariant-method request."""
    from afv_seat_opt.floor_base import BASES, make_base
    base = req.get('base', 'track')
    if base not in BASES:
        raise SeatOptError(f'base: expected one of {BASES}, got {base!r}')
    road = req.get('road', 'paper-track')
    options: dict[str, Any] = {}
    if road == 'iso8608':
        options = {'road_class': str(req.get('road_class', 'C')),
                   'seed': _int(req, 'road_seed', 0, 0)}
    duration = req.get('duration')
    if duration is not None:
        duration = check_positive(duration, 'duration')
    return make_base(base, preset=str(req.get('preset', 'plausible')), road=road,
                     speed_kmh=check_positive(req.get('speed_kmh', 40.0), 'speed_kmh'),
                     duration=duration, rate=check_positive(req.get('rate', 1000.0), 'rate'),
                     road_options=options)


def _headline(out: dict[str, Any], block: dict[str, Any]) -> None:
    """Road, speed, preset and the improvement (Wk-weighted r.m.s.) at the top level."""
    out.update(road=block['road'], speed_kmh=block['speed_kmh'], preset=block['preset'],
               base=block.get('base'),
               improvement_percent=block['improvement_percent']['weighted_rms'],
               before_after=block)


def _method1(req: dict[str, Any], series: dict[str, Any] | None = None) -> dict[str, Any]:
    from afv_seat_opt.invariant_points import (METHOD1_FORMULAS, PAPER_METHOD1_RESULT,
                                               method1_both)
    from afv_seat_opt.report import two_dof_before_after
    from afv_seat_opt.two_dof import PAPER_NOMINAL
    formula = req.get('formula', 'corrected')
    if formula not in METHOD1_FORMULAS:
        raise SeatOptError(f'formula: expected one of {METHOD1_FORMULAS}, got {formula!r}')
    ms, mt, kt = (req.get(k, PAPER_NOMINAL[k]) for k in ('ms', 'mt', 'Kt'))
    both = method1_both(ms, mt, kt)
    best = both[formula]
    inputs = best.inputs
    nominal = {**inputs, 'Cs': PAPER_NOMINAL['Cs'], 'Ks': PAPER_NOMINAL['Ks']}
    points = {'nominal (Fig. 8a)': nominal,
              f'method 1 ({formula})': {**inputs, 'Cs': best.Cs, 'Ks': best.Ks}}
    block = two_dof_before_after(points, _base(req), *points, series=series)
    out = {'method': 'invariant-closed-form', 'formula': formula, 'Ks': best.Ks, 'Cs': best.Cs,
           'cushion_stiffness': best.Ks, 'cushion_damping': best.Cs,
           'objective': None, 'ms': inputs['ms'], 'mt': inputs['mt'], 'Kt': inputs['Kt'],
           'formulas': {k: {'Ks': v.Ks, 'Cs': v.Cs} for k, v in both.items()},
           'paper_reported': dict(PAPER_METHOD1_RESULT),
           'note': 'Cs from eq 17 with (ms+mt)^4 (ERRATA 1); as printed (ms*mt)^4 also given. '
                   'Ks, Cs are the 2-dof thigh/pelvis-seat (cushion) values (ERRATA 11). '
                   'Nominal for the before/after run: Ks, Cs of section 3.3.1 with these '
                   'ms, mt, Kt.'}
    _headline(out, block)
    return out


def _int(req, key, default, low=1):
    value = req.get(key, default)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or int(value) != value \
            or value < low:
        raise SeatOptError(f'{key}: expected an integer >= {low}, got {value!r}')
    return int(value)


def _method2(req: dict[str, Any], series: dict[str, Any] | None = None) -> dict[str, Any]:
    from afv_seat_opt.invariant_points import (PAPER_GA_SETTINGS, PAPER_METHOD2_POINT,
                                               PAPER_WEIGHTS, method2_optimise)
    from afv_seat_opt.report import method2_comparison, two_dof_before_after
    from afv_seat_opt.two_dof import PAPER_NOMINAL
    base = _base(req)      # validated before the (long) search
    res = method2_optimise(
        bounds=req.get('bounds'), weights=req.get('weights', PAPER_WEIGHTS),
        seed=_int(req, 'seed', 1, 0), algorithm=req.get('algorithm', 'ga'),
        population=_int(req, 'population', PAPER_GA_SETTINGS['population'], 4),
        generations=_int(req, 'generations', PAPER_GA_SETTINGS['generations']),
        tolerance=req.get('tolerance', PAPER_GA_SETTINGS['tolerance']),
        restarts=_int(req, 'restarts', 1))
    out = res.as_dict()
    out.update(cushion_stiffness=res.point['Ks'], cushion_damping=res.point['Cs'])
    if req.get('compare', True):
        out['comparison'] = method2_comparison(res, req.get('weights', PAPER_WEIGHTS),
                                               base=base)
    points = {'nominal (Fig. 8a)': dict(PAPER_NOMINAL),
              'paper GA point (Fig. 9)': dict(PAPER_METHOD2_POINT),
              'minimiser of F': dict(res.point)}
    block = two_dof_before_after(points, base, 'nominal (Fig. 8a)', 'minimiser of F',
                                 series=series)
    _headline(out, block)
    return out


def _comfort(req: dict[str, Any], series: dict[str, Any] | None = None) -> dict[str, Any]:
    from afv_seat_opt.comfort_opt import (DEFAULT_STATIC_SAG_LIMIT, ComfortProblem,
                                          comfort_series, optimise_comfort, pareto_front)
    if req.get('base') is not None:
        raise SeatOptError(f"base: only for the invariant methods (the comfort method runs the "
                           f"14-dof model itself), got {req['base']!r}")
    speeds = req.get('speeds_kmh', (20.0, 30.0, 40.0, 50.0))
    if isinstance(speeds, (int, float)):
        speeds = (speeds,)
    problem = ComfortProblem(
        preset=str(req.get('preset', 'plausible')), road=req.get('road', 'paper-track'),
        speed_kmh=check_positive(req.get('speed_kmh', 40.0), 'speed_kmh'),
        speeds_kmh=tuple(speeds), road_class=str(req.get('road_class', 'C')),
        location=req.get('location', 'seat'),
        travel_limit=check_positive(req.get('travel_limit', 0.05), 'travel_limit'),
        static_sag_limit=check_nonnegative(
            req.get('static_sag_limit', DEFAULT_STATIC_SAG_LIMIT), 'static_sag_limit'))
    variables = tuple(req.get('variables', ('seat_stiffness', 'seat_damping')))
    out = optimise_comfort(problem, req.get('bounds'), variables, seed=_int(req, 'seed', 1, 0),
                           population=_int(req, 'population', 10, 2),
                           generations=_int(req, 'generations', 25))
    if req.get('pareto', False):
        out['pareto'] = pareto_front(problem, req.get('bounds'), variables,
                                     seed=_int(req, 'seed', 1, 0))['points']
    if series is not None:
        best = {k: out[k] for k in ('seat_stiffness', 'seat_damping', 'cushion_stiffness',
                                    'cushion_damping')}
        series.update(comfort_series(problem, problem.nominal(), best))
    return out


def to_json(result: dict[str, Any]) -> str:
    """The result as one JSON document (strict: no NaN/Infinity)."""
    return json.dumps(jsonable(result), allow_nan=False)
