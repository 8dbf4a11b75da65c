"""Side-by-side reports and the before/after comparison of the paper's Figs 8(a) and 9.

Every before/after block states the road, speed, base and model preset, the figures of the
nominal and the optimised parameters (:class:`afv_dynamics.comfort.SignalFigures` keys: of a
record, all of them; of a spectrum, those it determines, see
:func:`afv_dynamics.comfort.spectrum_figures`), and the improvement over the nominal in
percent (100 (nominal - optimised) / nominal, positive = better) of each of
:data:`IMPROVEMENT_KEYS` that both have.
"""
from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from afv_dynamics.comfort import FIGURE_KEYS, signal_figures
from afv_interfaces.errors import user_path
from afv_seat_opt.floor_base import BaseMotion, base_response, describe_base, track_base
from afv_seat_opt.invariant_points import (
    PAPER_METHOD2_POINT,
    PAPER_WEIGHTS,
    Method2Result,
    evaluate_point,
)
from afv_seat_opt.two_dof import PAPER_NOMINAL, PAPER_TRACK_SPEED_KMH, SeatModel2Dof

#: The figures whose improvement is reported (those of them both sides have).
IMPROVEMENT_KEYS = ('peak_m_s2', 'rms_m_s2', 'weighted_rms_m_s2', 'vdv_m_s1_75',
                    'absorbed_power_w')


def acceleration_figures(accel: ArrayLike, fs: float) -> dict[str, Any]:
    """The :class:`~afv_dynamics.comfort.SignalFigures` (Wk) of one record, as a dict."""
    return signal_figures(accel, fs, 'Wk').to_dict()


def improvement_percent(nominal: dict[str, Any], optimised: dict[str, Any],
                        keys: Iterable[str] = IMPROVEMENT_KEYS) -> dict[str, float | None]:
    """100 (nominal - optimised) / nominal for each of ``keys`` that both have (None where
    the nominal is 0 or a value is missing).
    """
    out: dict[str, float | None] = {}
    for k in keys:
        if k not in nominal or k not in optimised:
            continue
        n, o = nominal[k], optimised[k]
        out[k] = None if n is None or o is None or n == 0 else 100.0 * (n - o) / n
    return out


def before_after_block(nominal: dict[str, Any], optimised: dict[str, Any],
                       context: dict[str, Any], quantity: str = 'seat.acceleration',
                       labels: tuple[str, str] = ('nominal', 'optimised')) -> dict[str, Any]:
    """The JSON block of a Figs 8(a)/9 comparison: context (road, speed, preset, base, model),
    both sets of figures and the improvement in percent.
    """
    return {'quantity': quantity, **context, 'labels': list(labels),
            'nominal': {k: nominal[k] for k in FIGURE_KEYS if k in nominal},
            'optimised': {k: optimised[k] for k in FIGURE_KEYS if k in optimised},
            'improvement_percent': improvement_percent(nominal, optimised)}


def two_dof_model(point: dict[str, float], seat_damping: float = 0.0) -> SeatModel2Dof:
    """Fig. 2 model of a point (ms, mt, Cs, Ks, Kt); Ct = ``seat_damping`` (0: the paper)."""
    return SeatModel2Dof.from_symbols(point['ms'], point['mt'], point['Cs'], point['Ks'],
                                      point['Kt'], seat_damping)


def two_dof_figures(point: dict[str, float], base: BaseMotion) -> dict[str, Any]:
    """Seat (mt) and occupant (ms) acceleration figures of a point on ``base``."""
    res = base_response(two_dof_model(point), base)
    return {'seat': acceleration_figures(res['seat.acceleration'], base.rate),
            'occupant': acceleration_figures(res['occupant.acceleration'], base.rate)}


def two_dof_before_after(points: dict[str, dict[str, float]], base: BaseMotion,
                         nominal: str, optimised: str,
                         series: dict[str, Any] | None = None) -> dict[str, Any]:
    """Before/after block of the 2-dof seat (mt) acceleration for the labelled ``points``.

    ``nominal`` and ``optimised`` name two of them. If ``series`` is a dict it is filled
    with the time histories (t, one curve per label) for a plot.
    """
    curves, figures = {}, {}
    for label, point in points.items():
        res = base_response(two_dof_model(point), base)
        curves[label] = res['seat.acceleration']
        figures[label] = acceleration_figures(curves[label], base.rate)
    desc = describe_base(base)
    context = {'road': desc['road'], 'speed_kmh': desc['speed_kmh'], 'preset': desc['preset'],
               'base': base.kind, 'model': '2-dof occupant-seat (Fig. 2), Ct = 0',
               'base_description': desc}
    block = before_after_block(figures[nominal], figures[optimised], context,
                               'seat.acceleration', (nominal, optimised))
    block['points'] = {label: {**points[label], 'seat': figures[label]} for label in points}
    if series is not None:
        series.update(t=base.t, curves=curves, xlabel='time (s)',
                      ylabel='seat (mt) acceleration (m/s$^2$)',
                      title=f'2-dof seat acceleration, {desc["road"]} {desc["speed_kmh"]:g} km/h, '
                            + ('track applied directly (ERRATA 11)' if base.kind == 'track'
                               else f'floor of the 14-dof model ({desc["preset"]})'))
    return block


def method2_comparison(result: Method2Result, weights: Sequence[float] = PAPER_WEIGHTS,
                       speed_kmh: float = PAPER_TRACK_SPEED_KMH,
                       base: BaseMotion | None = None) -> dict[str, Any]:
    """Nominal, the paper's reported point and the minimiser found, each with F (ERRATA 10)
    and the seat and occupant acceleration it gives on ``base`` (default: the paper's track
    at ``speed_kmh`` applied directly, ERRATA 11).
    """
    base = base if base is not None else track_base('paper-track', speed_kmh)
    rows: dict[str, Any] = {}
    for name, point in (('nominal', PAPER_NOMINAL), ('paper', PAPER_METHOD2_POINT),
                        ('minimiser', result.point)):
        ev = evaluate_point(point, weights)
        rows[name] = {**ev['point'], 'objective': ev['objective'],
                      'log10_objective': ev['log10_objective'],
                      'response': two_dof_figures(ev['point'], base)}
    rows['base'] = describe_base(base)
    return rows


def _draw_curves(ax, t, series: dict[str, np.ndarray], title: str, xlabel: str,
                 ylabel: str, log: bool) -> None:
    for label, y in series.items():
        (ax.loglog if log else ax.plot)(t, y, label=label, lw=1)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend()


def before_after_png(path: str, t: ArrayLike, series: dict[str, np.ndarray], title: str,
                     xlabel: str = 'time (s)',
                     ylabel: str = 'seat acceleration (m/s$^2$)', log: bool = False) -> None:
    """One curve per label (Figs 8(a) and 9 overlaid); ``log`` for spectra."""
    from matplotlib.figure import Figure
    fig = Figure(figsize=(8, 4))
    ax = fig.subplots()
    _draw_curves(ax, t, series, title, xlabel, ylabel, log)
    fig.tight_layout()
    with user_path(path, 'write the plot'):
        fig.savefig(path, dpi=120)


def comfort_pareto_series(result: dict[str, Any]) -> dict[str, Any]:
    """What the Pareto panel draws, from a comfort result with a ``pareto`` front: the front
    (a_w against travel, sorted by travel), the nominal seat, the chosen optimum (with its
    feasibility) and the travel limit.
    """
    return {'points': [(p['travel'], p['weighted_rms_m_s2']) for p in result['pareto']],
            'nominal': (result['nominal']['figures']['travel'],
                        result['nominal']['figures']['weighted_rms_m_s2']),
            'optimum': (result['figures']['travel'], result['objective']),
            'optimum_feasible': bool(result['feasible']),
            'travel_limit': result['travel_limit_m'],
            'quantity': result['location'], 'travel': result.get('travel', 'seat travel')}


def _draw_pareto(ax, pareto: dict[str, Any]) -> None:
    travel, aw = (np.array(v, float) for v in zip(*pareto['points'], strict=True))
    ax.plot(travel, aw, 'o-', ms=4, lw=1, label=f'Pareto front (NSGA-II, {len(travel)} points)')
    ax.plot(*pareto['nominal'], 's', ms=8, color='tab:red', label='nominal seat')
    ax.plot(*pareto['optimum'], '*', ms=13, color='tab:green',
            label='chosen optimum' + ('' if pareto['optimum_feasible'] else ' (INFEASIBLE)'))
    ax.axvline(pareto['travel_limit'], ls='--', color='grey',
               label=f"travel limit {pareto['travel_limit']:g} m")
    ax.set_xlabel(f"seat travel, {pareto['travel']} (m)")
    ax.set_ylabel(f"a_w of {pareto['quantity']} (m/s$^2$)")
    ax.set_title('comfort against seat travel', fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)


def series_png(path: str, series: dict[str, Any], pareto: dict[str, Any] | None = None) -> None:
    """:func:`before_after_png` of a ``series`` dict filled by the request layer.

    With ``pareto`` (:func:`comfort_pareto_series`) the same file gets a second panel below
    the before/after one: the front a_w against travel, nominal and chosen optimum marked,
    the travel limit dashed.
    """
    args = (series['t'], series['curves'], series['title'], series.get('xlabel', 'time (s)'),
            series.get('ylabel', 'seat acceleration (m/s$^2$)'), bool(series.get('log', False)))
    if pareto is None:
        before_after_png(path, *args)
        return
    from matplotlib.figure import Figure
    fig = Figure(figsize=(8, 8))
    (top, bottom) = fig.subplots(2, 1)
    _draw_curves(top, *args)
    _draw_pareto(bottom, pareto)
    fig.tight_layout()
    with user_path(path, 'write the plot'):
        fig.savefig(path, dpi=120)
