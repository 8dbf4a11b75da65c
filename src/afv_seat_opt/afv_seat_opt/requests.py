"""One request -> one JSON-ready answer: shared by the CLI and the optimiser node.

A request is a settings object of :mod:`afv_seat_opt.settings` (one class per method,
owning every default and check), or its JSON form ``{"method": ..., setting: value, ...}``
(docs/schemas/seat_opt_request.schema.json):

* ``invariant-closed-form`` (:class:`~afv_seat_opt.settings.ClosedFormRequest`): eq 17,
  both formulas reported (ERRATA 1), ``formula`` picks the headline Ks, Cs.
* ``invariant-ga`` (:class:`~afv_seat_opt.settings.InvariantGaRequest`): eqs 18-23.
* both invariant methods run the 2-dof model before and after (Figs 8(a)/9) on ``base``
  ('track': the road applied directly to the 2-dof base as the paper did; 'floor': the
  chassis floor under the seat from the 14-dof model of ``preset``, see
  :mod:`afv_seat_opt.floor_base`).
* ``comfort`` (:class:`~afv_seat_opt.settings.ComfortRequest`): the 14-dof model itself.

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

``run_request(request, series, monitor)`` fills the dict ``series`` (if given) with the
curves of the before/after plot (see :func:`afv_seat_opt.report.series_png`) and reports
progress to ``monitor`` (:class:`~afv_seat_opt.progress.Monitor`), which can also stop it.
"""
from __future__ import annotations

import json
from collections.abc import Callable, Mapping
from typing import Any

from afv_dynamics.jsonable import jsonable
from afv_interfaces.specs import Settings
from afv_seat_opt.comfort_opt import (
    ComfortProblem,
    comfort_series,
    optimise_comfort,
    pareto_front,
)
from afv_seat_opt.floor_base import make_base
from afv_seat_opt.invariant_points import (
    PAPER_METHOD1_RESULT,
    PAPER_METHOD2_POINT,
    method1_both,
    method2_optimise,
)
from afv_seat_opt.progress import Monitor
from afv_seat_opt.report import method2_comparison, two_dof_before_after
from afv_seat_opt.settings import (
    ClosedFormRequest,
    ComfortRequest,
    InvariantGaRequest,
    InvariantRunSettings,
    SeatOptRequest,
    parse_request,
)
from afv_seat_opt.two_dof import PAPER_NOMINAL


def run_request(request: SeatOptRequest | Mapping[str, Any],
                series: dict[str, Any] | None = None,
                monitor: Monitor | None = None) -> dict[str, Any]:
    """Run ``request`` (settings, or their JSON form, checked first: :class:`SpecError`
    names the key); the core raises :class:`SeatOptError` for what only a run can find.

    ``series``: an optional dict, filled with the before/after curves for a plot.
    ``monitor``: sees the run's progress and may cancel it (``OptimisationCancelled``).
    """
    settings = request if isinstance(request, Settings) else parse_request(request)
    monitor = monitor if monitor is not None else Monitor()
    out = _RUNNERS[settings.method](settings, series, monitor)
    monitor.finish(out.get('objective'))
    return out


def _base(settings: InvariantRunSettings):
    """The 2-dof base motion of an invariant-method request."""
    options: dict[str, Any] = {}
    if settings.road == 'iso8608':
        options = {'road_class': settings.road_class, 'seed': settings.road_seed}
    return make_base(settings.base, preset=settings.preset, road=settings.road,
                     speed_kmh=settings.speed_kmh, duration=settings.duration_s,
                     rate=settings.sample_rate_hz, road_options=options)


def _headline(out: dict[str, Any], block: dict[str, Any]) -> None:
    """Road, speed, preset and the improvement (Wk-weighted r.m.s.) at the top level."""
    out.update(road=block['road'], speed_kmh=block['speed_kmh'], preset=block['preset'],
               base=block.get('base'),
               improvement_percent=block['improvement_percent']['weighted_rms_m_s2'],
               before_after=block)


def _method1(settings: ClosedFormRequest, series: dict[str, Any] | None,
             monitor: Monitor) -> dict[str, Any]:
    formula = settings.formula
    monitor.stage('closed form')
    both = method1_both(settings.occupant_mass_kg, settings.seat_mass_kg,
                        settings.seat_stiffness_n_per_m)
    monitor.evaluated(len(both))
    best = both[formula]
    inputs = best.inputs
    nominal = {**inputs, 'Cs': PAPER_NOMINAL['Cs'], 'Ks': PAPER_NOMINAL['Ks']}
    points = {'nominal (Fig. 8a)': nominal,
              f'method 1 ({formula})': {**inputs, 'Cs': best.Cs, 'Ks': best.Ks}}
    monitor.stage('before/after')
    block = two_dof_before_after(points, _base(settings), *points, series=series)
    out = {'method': settings.method, 'formula': formula, 'Ks': best.Ks, 'Cs': best.Cs,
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


def _method2(settings: InvariantGaRequest, series: dict[str, Any] | None,
             monitor: Monitor) -> dict[str, Any]:
    base = _base(settings)      # made before the (long) search: a bad road fails at once
    res = method2_optimise(settings, monitor=monitor)
    out = res.as_dict()
    out.update(cushion_stiffness=res.point['Ks'], cushion_damping=res.point['Cs'])
    monitor.stage('before/after')
    out['comparison'] = method2_comparison(res, settings.weights, base=base)
    points = {'nominal (Fig. 8a)': dict(PAPER_NOMINAL),
              'paper GA point (Fig. 9)': dict(PAPER_METHOD2_POINT),
              'minimiser of F': dict(res.point)}
    block = two_dof_before_after(points, base, 'nominal (Fig. 8a)', 'minimiser of F',
                                 series=series)
    _headline(out, block)
    return out


def _comfort(settings: ComfortRequest, series: dict[str, Any] | None,
             monitor: Monitor) -> dict[str, Any]:
    problem = ComfortProblem(settings)
    out = optimise_comfort(problem, monitor=monitor)
    if settings.pareto:
        out['pareto'] = pareto_front(problem, monitor=monitor)['points']
    if series is not None:
        monitor.stage('before/after')
        best = {k: out[k] for k in ('seat_stiffness', 'seat_damping', 'cushion_stiffness',
                                    'cushion_damping')}
        series.update(comfort_series(problem, problem.nominal(), best))
    return out


_RUNNERS: dict[str, Callable[..., dict[str, Any]]] = {
    ClosedFormRequest.method: _method1, InvariantGaRequest.method: _method2,
    ComfortRequest.method: _comfort}


def to_json(result: dict[str, Any]) -> str:
    """The result as one JSON document (strict: no NaN/Infinity)."""
    return json.dumps(jsonable(result), allow_nan=False)
