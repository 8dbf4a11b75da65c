"""One request -> one JSON-ready answer: shared by the CLI and the optimiser node.

A request is a flat dict (every key optional except ``method``):

* ``method``: 'invariant-closed-form' (method 1), 'invariant-ga' (method 2) or 'comfort'.
* method 1: ``ms``, ``mt`` (kg), ``Kt`` (N/m); both eq-17 formulas are reported.
* method 2: ``bounds`` {ms, mt, Cs, Ks, Kt: [low, high]} (eq 23 default), ``weights``
  [b1..b4], ``seed``, ``algorithm`` ('ga' | 'de'), ``population``, ``generations``,
  ``tolerance``, ``restarts``.
* comfort: ``preset``, ``road`` ('paper-track' | 'iso8608'), ``speed_kmh``, ``speeds_kmh``,
  ``road_class``, ``location`` ('seat' | 'head'), ``travel_limit`` (m), ``variables``,
  ``bounds`` {seat_stiffness, seat_damping, cushion_stiffness, cushion_damping: [low, high]},
  ``seed``, ``population``, ``generations``, ``pareto`` (bool).

The answer always carries ``Ks``, ``Cs`` (N/m, N s/m) and ``objective``. For the invariant
methods Ks, Cs are the 2-dof thigh/pelvis-to-seat values, i.e. the *cushion* (Kth, Cth,
ERRATA 11), also given as ``cushion_stiffness``/``cushion_damping``; no ``seat_stiffness``
key is set so that the dynamics node does not mistake them for the seat suspension. The
comfort answer carries ``seat_stiffness``/``seat_damping`` (Kp, Cp), and Ks/Cs = Kth/Cth.
"""
from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

from afv_seat_opt.errors import SeatOptError, check_positive

METHODS = ('invariant-closed-form', 'invariant-ga', 'comfort')


def run_request(request: dict[str, Any]) -> dict[str, Any]:
    """Validate and run ``request``; raises :class:`SeatOptError` with the field named."""
    if not isinstance(request, dict):
        raise SeatOptError(f'request: expected a mapping, got {type(request).__name__}')
    method = request.get('method')
    if method not in METHODS:
        raise SeatOptError(f'method: expected one of {METHODS}, got {method!r}')
    if method == 'invariant-closed-form':
        return _method1(request)
    if method == 'invariant-ga':
        return _method2(request)
    return _comfort(request)


def _method1(req: dict[str, Any]) -> dict[str, Any]:
    from afv_seat_opt.invariant_points import PAPER_METHOD1_RESULT, method1_both
    from afv_seat_opt.two_dof import PAPER_NOMINAL
    ms, mt, kt = (req.get(k, PAPER_NOMINAL[k]) for k in ('ms', 'mt', 'Kt'))
    both = method1_both(ms, mt, kt)
    best = both['corrected']
    return {'method': 'invariant-closed-form', 'Ks': best.Ks, 'Cs': best.Cs,
            'cushion_stiffness': best.Ks, 'cushion_damping': best.Cs,
            'objective': None, 'ms': best.inputs['ms'], 'mt': best.inputs['mt'],
            'Kt': best.inputs['Kt'],
            'formulas': {k: {'Ks': v.Ks, 'Cs': v.Cs} for k, v in both.items()},
            'paper_reported': dict(PAPER_METHOD1_RESULT),
            'note': 'Cs from eq 17 with (ms+mt)^4 (ERRATA 1); as printed (ms*mt)^4 also given. '
                    'Ks, Cs are the 2-dof thigh/pelvis-seat (cushion) values (ERRATA 11).'}


def _int(req, key, default, low=1):
    value = req.get(key, default)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or int(value) != value \
            or value < low:
        raise SeatOptError(f'{key}: expected an integer >= {low}, got {value!r}')
    return int(value)


def _method2(req: dict[str, Any]) -> dict[str, Any]:
    from afv_seat_opt.invariant_points import PAPER_GA_SETTINGS, PAPER_WEIGHTS, method2_optimise
    from afv_seat_opt.report import method2_comparison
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
        out['comparison'] = method2_comparison(res, req.get('weights', PAPER_WEIGHTS))
    return out


def _comfort(req: dict[str, Any]) -> dict[str, Any]:
    from afv_seat_opt.comfort_opt import ComfortProblem, optimise_comfort, pareto_front
    speeds = req.get('speeds_kmh', (20.0, 30.0, 40.0, 50.0))
    if isinstance(speeds, (int, float)):
        speeds = (speeds,)
    problem = ComfortProblem(
        preset=str(req.get('preset', 'plausible')), road=req.get('road', 'paper-track'),
        speed_kmh=check_positive(req.get('speed_kmh', 40.0), 'speed_kmh'),
        speeds_kmh=tuple(speeds), road_class=str(req.get('road_class', 'C')),
        location=req.get('location', 'seat'),
        travel_limit=check_positive(req.get('travel_limit', 0.05), 'travel_limit'))
    variables = tuple(req.get('variables', ('seat_stiffness', 'seat_damping')))
    out = optimise_comfort(problem, req.get('bounds'), variables, seed=_int(req, 'seed', 1, 0),
                           population=_int(req, 'population', 10, 2),
                           generations=_int(req, 'generations', 25))
    out['Ks'], out['Cs'] = out['cushion_stiffness'], out['cushion_damping']
    if req.get('pareto', False):
        out['pareto'] = pareto_front(problem, req.get('bounds'), variables,
                                     seed=_int(req, 'seed', 1, 0))['points']
    return out


def jsonable(obj: Any) -> Any:
    """numpy scalars/arrays -> plain values; non-finite floats -> None."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(float(obj)) else None
    return obj


def to_json(result: dict[str, Any]) -> str:
    """The result as one JSON document (strict: no NaN/Infinity)."""
    return json.dumps(jsonable(result), allow_nan=False)
