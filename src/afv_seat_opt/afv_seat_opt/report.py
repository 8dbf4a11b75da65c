"""Side-by-side reports and the before/after comparison of the paper's Figs 8(a) and 9."""
from __future__ import annotations

from typing import Any

import numpy as np

from afv_seat_opt.invariant_points import (PAPER_METHOD2_POINT, PAPER_WEIGHTS, Method2Result,
                                           evaluate_point)
from afv_seat_opt.two_dof import PAPER_NOMINAL, SeatModel2Dof, paper_track_response


def acceleration_figures(accel, fs: float) -> dict[str, float]:
    """Peak |a|, r.m.s. and ISO 2631-1 Wk-weighted r.m.s. (m/s^2) of one record."""
    from afv_dynamics.comfort import comfort_figures
    fig = comfort_figures(np.asarray(accel, float), fs, 'Wk')
    return {'peak': float(np.abs(accel).max()), 'rms': fig.rms,
            'weighted_rms': fig.weighted_rms, 'vdv': fig.vdv}


def two_dof_track_figures(point: dict[str, float], speed_kmh: float = 40.0,
                          fs: float = 1000.0) -> dict[str, Any]:
    """Seat (mt) and occupant (ms) acceleration figures on the paper's track, base = track."""
    model = SeatModel2Dof.from_symbols(point['ms'], point['mt'], point['Cs'], point['Ks'],
                                       point['Kt'])
    res = paper_track_response(model, speed_kmh, fs)
    return {'seat': acceleration_figures(res['seat.acceleration'], fs),
            'occupant': acceleration_figures(res['occupant.acceleration'], fs)}


def method2_comparison(result: Method2Result, weights=PAPER_WEIGHTS,
                       speed_kmh: float = 40.0) -> dict[str, Any]:
    """Nominal, the paper's reported point and the minimiser found, each with F (ERRATA 10)
    and the seat and occupant acceleration it gives on the paper's track (applied directly,
    ERRATA 11)."""
    rows = {}
    for name, point in (('nominal', PAPER_NOMINAL), ('paper', PAPER_METHOD2_POINT),
                        ('minimiser', result.point)):
        ev = evaluate_point(point, weights)
        rows[name] = {**ev['point'], 'objective': ev['objective'],
                      'log10_objective': ev['log10_objective'],
                      'track': two_dof_track_figures(ev['point'], speed_kmh)}
    rows['track'] = {'road': 'paper-track applied directly to the 2-dof base (ERRATA 11)',
                     'speed_kmh': speed_kmh, 'amplitude_m': 0.15, 'wavelength_m': 4.0}
    return rows


def before_after_png(path: str, t, series: dict[str, np.ndarray], title: str) -> None:
    """Seat acceleration time histories, one curve per label (Figs 8(a) and 9 overlaid)."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8, 4))
    for label, y in series.items():
        ax.plot(t, y, label=label, lw=1)
    ax.set_xlabel('time (s)')
    ax.set_ylabel('seat acceleration (m/s$^2$)')
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
