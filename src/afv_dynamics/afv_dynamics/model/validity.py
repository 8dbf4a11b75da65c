"""Where the linear model's answers hold: suspension travel and wheel load per station.

Sign conventions (z up, displacements from static equilibrium, as the model's states):

* **Suspension travel** of station i, positive in **jounce** (the wheel moving up towards
  the hull, the suspension compressing): ``travel_i = Yw_i - (Y + x_i theta)``. This is
  how much the distance "chassis at station i minus wheel i" has *shrunk* from its static
  value; that distance itself is positive in rebound (z up), so the issue's "chassis minus
  wheel, positive in jounce" is read as its compression. Rebound travel is ``-travel``.
* **Wheel load**: the force in the track pad, compressive positive. Its dynamic part is
  ``Kw (a_i - Yw_i) + Cw (da_i/dt - dYw_i/dt)`` (``input_mode='paper'``: without the
  Cw da_i/dt term, as the printed B); the total is the static load plus that. A total below
  zero means the linear pad is *pulling* the wheel down: a real wheel leaves the ground.
* **Static wheel loads** come from the static equilibrium K q_s = F_g (gravity on every
  mass, occupant included; the chassis weight acts at its c.g.), so the seven loads share
  the weight as the stiffnesses do (statically indeterminate), not as weight / 7:
  ``S_i = -Kw_i Yw_i,s``; they sum to the total weight.

Time domain: :func:`station_series` (travel and dynamic load from states and inputs) and
:func:`validity_figures` (per-station peak jounce, peak rebound, minimum total load,
fraction of time in lift-off, and warnings with where and how long). Frequency domain
(random roads): :func:`random_road_validity`, r.m.s. travel and load from the PSD response
and the Gaussian probabilities of lift-off, P(load < 0) = Phi(-S / sigma_load), and of
reaching a stop, Phi(-c_bump / sigma_travel) + Phi(-c_rebound / sigma_travel).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy.special import ndtr

from afv_dynamics.model.assembly import BOUNCE, N_DOF, PITCH, WHEEL0, assemble
from afv_dynamics.model.freqresp import FrequencyResponse
from afv_dynamics.model.params import N_WHEELS, ModelParams
from afv_dynamics.model.statespace import N_STATES, VehicleOccupantModel

#: At most this many warnings are listed (the count of all is given beside them).
MAX_WARNINGS = 50


def weights(params: ModelParams) -> np.ndarray:
    """Gravity force on each dof (N, negative: down); none on the pitch (c.g.)."""
    o, v = params.occupant, params.vehicle
    masses = [o.head_mass, o.upper_torso_mass, o.lower_torso_mass, o.thigh_pelvis_mass,
              v.seat_mass, v.chassis_mass, 0.0, *v.wheel_masses]
    return -v.gravity * np.asarray(masses, dtype=float)


def static_displacements(params: ModelParams) -> np.ndarray:
    """Static deflection q_s (14 dof, m / rad) from the unloaded state: K q_s = F_g."""
    return np.linalg.solve(assemble(params).stiffness, weights(params))


def static_wheel_loads(params: ModelParams) -> np.ndarray:
    """Static track-pad force under each road wheel (N, compressive positive)."""
    q = static_displacements(params)
    kw = np.array([t.stiffness for t in params.vehicle.track])
    return -kw * q[WHEEL0:WHEEL0 + N_WHEELS]


@dataclass(frozen=True)
class StationRows:
    """Linear maps of the state (28) and input (14) to the 7 travels and 7 dynamic loads."""

    travel: np.ndarray            # (7, 28)
    travel_rate: np.ndarray       # (7, 28) d travel / dt
    load: np.ndarray              # (7, 28)
    load_input: np.ndarray        # (7, 14)

    @classmethod
    def of(cls, params: ModelParams, input_mode: str = 'full') -> StationRows:
        v = params.vehicle
        travel = np.zeros((N_WHEELS, N_STATES))
        rate = np.zeros((N_WHEELS, N_STATES))
        load = np.zeros((N_WHEELS, N_STATES))
        load_input = np.zeros((N_WHEELS, 2 * N_WHEELS))
        for i in range(N_WHEELS):
            w = WHEEL0 + i
            for row, offset in ((travel, 0), (rate, 1)):
                row[i, 2 * w + offset] = 1.0
                row[i, 2 * BOUNCE + offset] = -1.0
                row[i, 2 * PITCH + offset] = -v.wheel_positions[i]
            kw, cw = v.track[i].stiffness, v.track[i].damping
            load[i, 2 * w] = -kw
            load[i, 2 * w + 1] = -cw
            load_input[i, i] = kw
            if input_mode == 'full':
                load_input[i, N_WHEELS + i] = cw
        return cls(travel, rate, load, load_input)


def station_series(model: VehicleOccupantModel, states: np.ndarray, inputs: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Travel (N, 7, m, jounce positive) and dynamic wheel load (N, 7, N) of a run."""
    rows = StationRows.of(model.params, model.input_mode)
    return states @ rows.travel.T, states @ rows.load.T + inputs @ rows.load_input.T


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(first, end) sample index pairs of the True runs of a 1-D boolean array."""
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1), strict=True))


def validity_figures(time: np.ndarray, travel: np.ndarray, total_load: np.ndarray,
                     params: ModelParams) -> dict[str, Any]:
    """Per-station figures and warnings of a time-domain run (JSON-ready).

    ``total_load`` (N, 7) is static + dynamic (the linear model: may be negative; the
    non-linear model: >= 0, zero while the wheel is off the ground). A station is in
    lift-off where its total load is <= 0 (the linear pad pulling, or the non-linear pad
    idle: the wheel off the ground). Durations are counted in samples (each
    sample stands for one period).
    """
    time = np.asarray(time, dtype=float)
    dt = float(time[1] - time[0]) if time.size > 1 else 0.0
    v = params.vehicle
    static = static_wheel_loads(params)
    lifted = total_load <= 0.0
    stations = []
    for i in range(N_WHEELS):
        stations.append({
            'station': i + 1, 'x_m': v.wheel_positions[i],
            'static_load_n': float(static[i]),
            'peak_jounce_m': float(max(travel[:, i].max(), 0.0)),
            'peak_rebound_m': float(max(-travel[:, i].min(), 0.0)),
            'min_load_n': float(total_load[:, i].min()),
            'lift_off_fraction': float(lifted[:, i].mean()),
        })
    events = []
    for i in range(N_WHEELS):
        for kind, mask in (('lift-off', lifted[:, i]),
                           ('bump stop', travel[:, i] > v.bump_stop.clearance),
                           ('rebound stop', -travel[:, i] > v.rebound_stop.clearance)):
            for first, end in _runs(mask):
                events.append({'kind': kind, 'station': i + 1, 'start_s': float(time[first]),
                               'duration_s': float((end - first) * dt)})
    events.sort(key=lambda e: (e['start_s'], e['station']))
    summary: dict[tuple[str, int], dict[str, Any]] = {}
    for e in events:
        entry = summary.setdefault((e['kind'], e['station']), {
            'kind': e['kind'], 'station': e['station'], 'count': 0,
            'first_start_s': e['start_s'], 'total_duration_s': 0.0})
        entry['count'] += 1
        entry['total_duration_s'] += e['duration_s']
    return {
        'static_load_total_n': float(static.sum()),
        'bump_clearance_m': _finite_or_none(v.bump_stop.clearance),
        'rebound_clearance_m': _finite_or_none(v.rebound_stop.clearance),
        'stations': stations,
        'warning_count': len(events),
        'warning_summary': list(summary.values()),
        'warnings': events[:MAX_WARNINGS],
    }


def _finite_or_none(value: float) -> float | None:
    return float(value) if math.isfinite(value) else None


def warning_lines(figures: dict[str, Any], model_name: str) -> list[str]:
    """One line per kind and station: how often, first when and how long in all."""
    lines = []
    for entry in figures['warning_summary']:
        kind = entry['kind']
        if kind != 'lift-off':
            what = f'travel past the {kind} clearance'
        elif model_name == 'linear':
            what = 'the wheel would leave the ground (linear pad load < 0)'
        else:
            what = 'the wheel leaves the ground'
        lines.append(f'warning ({model_name} model): station {entry["station"]}: {what} '
                     f'{entry["count"]} time(s), first at {entry["first_start_s"]:.3f} s, '
                     f'{entry["total_duration_s"]:.3f} s in all')
    return lines


def station_frequency_response(model: VehicleOccupantModel) -> FrequencyResponse:
    """Travel (outputs 0..6) and dynamic load (7..13) per unit road at each wheel."""
    rows = StationRows.of(model.params, model.input_mode)
    c = np.vstack([rows.travel, rows.load])
    d = np.vstack([np.zeros((N_WHEELS, 2 * N_WHEELS)), rows.load_input])
    names = tuple(f'station_{i + 1}.travel' for i in range(N_WHEELS)) + tuple(
        f'station_{i + 1}.load' for i in range(N_WHEELS))
    return FrequencyResponse(model.A, model.B[:, :N_WHEELS], model.B[:, N_WHEELS:], c,
                             d[:, :N_WHEELS], d[:, N_WHEELS:], output_names=names)


def random_road_validity(model: VehicleOccupantModel, freq_hz: ArrayLike,
                         elevation_psd_m2_per_hz: ArrayLike, speed_m_s: float,
                         response: FrequencyResponse | None = None) -> dict[str, Any]:
    """R.m.s. travel and dynamic load per station on a Gaussian random road.

    ``elevation_psd_m2_per_hz``: one-sided PSD of the road elevation met in time at
    ``freq_hz`` (G(f) = Gd(f / V) / V for a spatial PSD Gd); every wheel meets the same road
    (x_1 - x_i) / V later. sigma^2 = integral |H(f)|^2 G(f) df (trapezoid on the grid).
    P(lift-off) = Phi(-S_i / sigma_load_i); P(stop) = Phi(-c_bump / sigma_travel_i) +
    Phi(-c_rebound / sigma_travel_i) (0 for a stop that is absent). ``response``: a
    :func:`station_frequency_response` to reuse across speeds.
    """
    freq = np.asarray(freq_hz, dtype=float)
    psd = np.asarray(elevation_psd_m2_per_hz, dtype=float)
    if freq.shape != psd.shape or freq.ndim != 1 or freq.size < 2:
        raise ValueError('freq_hz, elevation_psd_m2_per_hz: expected two 1-D arrays of the '
                         f'same length >= 2, got shapes {freq.shape} and {psd.shape}')
    params = model.params
    positions = np.asarray(params.vehicle.wheel_positions)
    lags = (positions[0] - positions) / float(speed_m_s)
    response = response or station_frequency_response(model)
    h = response.road(freq, lags)                                  # (F, 14)
    sigma = np.sqrt(np.trapezoid(np.abs(h) ** 2 * psd[:, None], freq, axis=0))
    travel_sigma, load_sigma = sigma[:N_WHEELS], sigma[N_WHEELS:]
    static = static_wheel_loads(params)
    v = params.vehicle
    with np.errstate(divide='ignore'):
        lift = ndtr(-static / load_sigma)
        stop = (ndtr(-v.bump_stop.clearance / travel_sigma)
                + ndtr(-v.rebound_stop.clearance / travel_sigma))
    return {
        'stations': [{'station': i + 1, 'rms_travel_m': float(travel_sigma[i]),
                      'rms_load_n': float(load_sigma[i]), 'static_load_n': float(static[i]),
                      'lift_off_probability': float(lift[i]),
                      'stop_probability': float(stop[i])} for i in range(N_WHEELS)],
        'max_lift_off_probability': float(lift.max()),
        'max_stop_probability': float(stop.max()),
    }


__all__ = ['MAX_WARNINGS', 'N_DOF', 'StationRows', 'random_road_validity', 'static_displacements',
           'static_wheel_loads', 'station_frequency_response', 'station_series',
           'validity_figures', 'warning_lines', 'weights']
