"""Comfort optimisation of the crew seat on the 14-dof composite model (beyond the paper).

Design variables: seat suspension Kp (``seat_stiffness``, N/m) and Cp (``seat_damping``,
N s/m), optionally the cushion Kth, Cth (``cushion_stiffness``, ``cushion_damping``),
each within user bounds. Objective: the ISO 2631-1 Wk-weighted r.m.s. acceleration a_w
(m/s^2) at the seat (``seat.acceleration``) or the head (``head.acceleration``).
Constraints:

* the seat travel (relative seat-to-floor displacement Yp - floor) stays within
  ``travel_limit_m``. The model is linear about the static equilibrium, so this is the
  *dynamic* stroke only; gravity does not enter it.
* the static sag of the seat suspension under the occupant and the seat,
  (m_occupant + m_seat) g / Kp, stays within ``static_sag_limit_m`` (0 disables it). The
  limit applies to the seat suspension (Kp) only: that is the spring whose stroke the
  travel limit is about. It is imposed exactly, as a lower bound on Kp,
  Kp >= (m_occupant + m_seat) g / static_sag_limit_m, combined with the user's bounds (the
  larger lower bound wins; the result names it in ``bounds_info``). The cushion sag
  m_occupant g / Kth (the whole occupant rests on the thigh/pelvis-to-seat element) is
  reported beside it (``static_sag_m``) but not limited. The default 0.075 m is an
  engineering default, the typical static deflection of a mechanical suspension seat under
  its occupant, not a value taken from a standard.

What to optimise, the bounds and the search budget are a
:class:`~afv_seat_opt.settings.ComfortRequest`, which owns their defaults and checks.

Roads:

* ``paper-track``: the paper's two (1 - cos) waves (A' = 0.15 m, lambda = 4 m) at
  ``speed_kmh``, every wheel meeting it lag_i = (x_1 - x_i)/V later. Time domain (exact FOH
  stepping of the 28-state model, Wk filtered from rest); a_w is the r.m.s. over the record
  (crossing + wheelbase + ``settle`` s); the travel is the peak |Yp - floor|.
* ``iso8608``: a random road of class ``road_class`` over the speeds ``speeds_kmh``, in the
  frequency domain: S_a(f) = Gd(f/V)/V over the class band, output PSD
  |sum_i H_i(f) exp(-j 2 pi f lag_i)|^2 S_a(f); a_w^2 = integral |Wk|^2 S_y df. The
  figure over the speed range is the r.m.s. over the speeds (``aggregate='rms'``) or the
  worst speed (``'max'``); the travel is 3 sigma (a Gaussian response exceeds it 0.3 % of
  the time) at the worst speed.

The search runs on log10 of each variable (they span decades) with scipy's seeded
differential_evolution (constraint by feasibility rules) and a COBYQA polish; the Pareto
front of a_w against travel uses pymoo's NSGA-II, in the same box (static-sag bound
included); both call a :class:`~afv_seat_opt.progress.Monitor` at every evaluation and
generation (progress, cancellation). The headline ``Ks``, ``Cs`` of a comfort result are
the seat suspension Kp, Cp (equal to ``seat_stiffness``, ``seat_damping``); the cushion is
``cushion_stiffness``, ``cushion_damping`` (Kth, Cth). Every result states the road, speed,
model preset and the improvement over the nominal seat in percent (``improvement_percent``:
a_w; ``before_after``: peak, r.m.s. and a_w of nominal and optimum and the improvement of
each). The figures use the keys of :class:`afv_dynamics.comfort.SignalFigures`: on the paper
track those of the record; on the random road those a spectrum determines
(:func:`afv_dynamics.comfort.spectrum_figures`: r.m.s., a_w, absorbed power, aggregated over
the speeds like a_w: the mean square over the speeds for ``'rms'``, the worst for ``'max'``).
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy import optimize

from afv_dynamics.comfort import signal_figures, spectrum_figures
from afv_dynamics.model import VehicleOccupantModel, build_model, load_preset, simulate
from afv_interfaces.specs import from_mapping
from afv_seat_opt.errors import SeatOptError, check_positive
from afv_seat_opt.paper import (
    PAPER_TRACK_AMPLITUDE,
    PAPER_TRACK_CYCLES,
    PAPER_TRACK_WAVELENGTH,
)
from afv_seat_opt.progress import Monitor
from afv_seat_opt.report import before_after_block
from afv_seat_opt.settings import (
    COMFORT_VARIABLES,
    LOCATIONS,
    ROADS,
    ComfortRequest,
)
from afv_seat_opt.two_dof import SETTLE_S
from afv_terrain.profiles import displacement_psd, make_profile, road_class_by_letter
from afv_terrain.profiles.iso8608 import DEFAULT_BAND

__all__ = ['ROADS', 'LOCATIONS', 'AGGREGATES', 'VARIABLE_NAMES', 'SYMBOLS', 'BOUND_TOLERANCE',
           'ComfortProblem', 'road_response', 'comfort_series', 'optimise_comfort',
           'pareto_front']

AGGREGATES = ('rms', 'max')
VARIABLE_NAMES = COMFORT_VARIABLES
SYMBOLS = {'seat_stiffness': 'Kp', 'seat_damping': 'Cp', 'cushion_stiffness': 'Kth',
           'cushion_damping': 'Cth'}
#: A variable is reported as sitting on a bound (``active_bounds``) when it is within this
#: fraction of the box's width in log10 space of the bound, |log10(v / bound)| <=
#: BOUND_TOLERANCE * log10(high / low): the search (differential evolution, COBYQA polish)
#: runs on log10 of the variables and, with the default budget, does not resolve a variable
#: much finer than that, so an optimum pressed against a bound typically stops short of it
#: (e.g. Kp = 199989 for the upper bound 200000 N/m). 1 % of the log width is about 3 % of
#: the value for the default Kp box, 5 % for the Cp box.
BOUND_TOLERANCE = 0.01


class ComfortProblem:
    """What to optimise (a :class:`~afv_seat_opt.settings.ComfortRequest`: preset, road,
    speed(s), location, limits, bounds, budget) and how a seat is evaluated.

    ``ComfortProblem(travel_limit_m=0.02)`` takes settings by name over ``settings`` (default:
    the request's defaults); ``aggregate`` ('rms' or 'max' over the iso8608 speeds), ``fs``
    (Hz, time-domain runs), ``settle`` (s after the crossing) and ``n_freq`` (spectrum
    lines) are how the figures are computed, not part of the request.
    """

    # The request's settings, read through (the request is the one source of their values).
    @property
    def preset(self) -> str:
        """``settings.preset``."""
        return self.settings.preset

    @property
    def road(self) -> str:
        """``settings.road``."""
        return self.settings.road

    @property
    def speed_kmh(self) -> float:
        """``settings.speed_kmh``."""
        return self.settings.speed_kmh

    @property
    def speeds_kmh(self) -> tuple[float, ...]:
        """``settings.speeds_kmh``."""
        return self.settings.speeds_kmh

    @property
    def road_class(self) -> str:
        """``settings.road_class``."""
        return self.settings.road_class

    @property
    def location(self) -> str:
        """``settings.location``."""
        return self.settings.location

    @property
    def travel_limit_m(self) -> float:
        """``settings.travel_limit_m``."""
        return self.settings.travel_limit_m

    @property
    def static_sag_limit_m(self) -> float:
        """``settings.static_sag_limit_m``."""
        return self.settings.static_sag_limit_m

    def __init__(self, settings: ComfortRequest | None = None, *, aggregate: str = 'rms',
                 fs: float = 500.0, settle: float = SETTLE_S, n_freq: int = 400,
                 **changes: Any) -> None:
        base = settings if settings is not None else ComfortRequest()
        self.settings = from_mapping(ComfortRequest, changes, base=base) if changes else base
        if aggregate not in AGGREGATES:
            raise SeatOptError(f'aggregate: expected one of {AGGREGATES}, got {aggregate!r}')
        self.aggregate = aggregate
        self.fs = check_positive(fs, 'fs')
        self.settle = settle
        self.n_freq = n_freq
        self._cache: dict[str, Any] = {}
        self.params = load_preset(self.preset)

    # -- description -------------------------------------------------------------------
    def describe(self) -> dict[str, Any]:
        out: dict[str, Any] = {'preset': self.preset, 'road': self.road,
                               'location': f'{self.location}.acceleration',
                               'travel_limit_m': self.travel_limit_m,
                               'static_sag_limit_m': self.static_sag_limit_m}
        if self.road == 'paper-track':
            out.update(speed_kmh=self.speed_kmh, amplitude_m=PAPER_TRACK_AMPLITUDE,
                       wavelength_m=PAPER_TRACK_WAVELENGTH, cycles=PAPER_TRACK_CYCLES,
                       domain='time', travel='peak |Yp - floor|')
        else:
            out.update(road_class=self.road_class, speeds_kmh=list(self.speeds_kmh),
                       aggregate=self.aggregate, domain='frequency',
                       travel='3 sigma |Yp - floor| at the worst speed')
        return out

    def nominal(self) -> dict[str, float]:
        v, o = self.params.vehicle, self.params.occupant
        return {'seat_stiffness': v.seat.stiffness, 'seat_damping': v.seat.damping,
                'cushion_stiffness': o.thigh_seat.stiffness,
                'cushion_damping': o.thigh_seat.damping}

    # -- static sag --------------------------------------------------------------------
    def static_sag(self, values: dict[str, float]) -> dict[str, float]:
        """Static deflections (m) under gravity: the seat suspension,
        (m_occupant + m_seat) g / Kp (what ``static_sag_limit_m`` bounds), the cushion,
        m_occupant g / Kth, and their sum (the drop of the occupant's seating point).
        """
        o, v = self.params.occupant, self.params.vehicle
        seat = (o.total_mass + v.seat_mass) * v.gravity / values['seat_stiffness']
        cushion = o.total_mass * v.gravity / values['cushion_stiffness']
        return {'seat_suspension': seat, 'cushion': cushion, 'total': seat + cushion}

    def min_seat_stiffness(self) -> float | None:
        """The least Kp (N/m) whose static sag is within ``static_sag_limit_m`` (None: no
        limit). Nudged up by ulps so that the sag computed from it never exceeds the limit.
        """
        limit = self.static_sag_limit_m
        if not limit:
            return None
        o, v = self.params.occupant, self.params.vehicle
        weight = (o.total_mass + v.seat_mass) * v.gravity
        kp = weight / limit
        while weight / kp > limit:
            kp = math.nextafter(kp, math.inf)
        return kp

    def lags(self, speed_kmh: float) -> np.ndarray:
        x = np.asarray(self.params.vehicle.wheel_positions, dtype=float)
        return (x[0] - x) / (speed_kmh / 3.6)

    # -- evaluation --------------------------------------------------------------------
    def model(self, values: dict[str, float]) -> VehicleOccupantModel:
        p = self.params.with_seat(values.get('seat_stiffness'), values.get('seat_damping'))
        p = p.with_cushion(values.get('cushion_stiffness'), values.get('cushion_damping'))
        return build_model(p)

    def _track_inputs(self):
        if 'track' not in self._cache:
            profile = make_profile('paper-track')
            speed = self.speed_kmh / 3.6
            x = np.asarray(self.params.vehicle.wheel_positions, dtype=float)
            duration = (profile.length + (x[0] - x[-1])) / speed + self.settle
            t = np.arange(0.0, duration, 1.0 / self.fs)
            lags = self.lags(self.speed_kmh)
            disp = np.column_stack([profile.elevation(speed * (t - lag)) for lag in lags])
            vel = np.column_stack([profile.slope(speed * (t - lag)) * speed for lag in lags])
            self._cache['track'] = (t, disp, vel)
        return self._cache['track']

    def time_response(self, values: dict[str, float]) -> dict[str, np.ndarray]:
        """Paper-track time histories (t, seat/head/floor acceleration, seat travel)."""
        t, disp, vel = self._track_inputs()
        res = simulate(self.model(values), t, disp, vel)
        return {'t': t, **{name: res.output(name) for name in (
            'seat.acceleration', 'head.acceleration', 'floor.acceleration',
            'floor.displacement', 'floor.velocity', 'seat_travel.displacement')}}

    def evaluate(self, values: dict[str, float]) -> dict[str, float]:
        """The figures at the location (SignalFigures keys) and the travel measure (m)."""
        self._cache['evaluations'] = self._cache.get('evaluations', 0) + 1
        if self.road == 'paper-track':
            r = self.time_response(values)
            figures = signal_figures(r[f'{self.location}.acceleration'], self.fs, 'Wk')
            return {**figures.to_dict(),
                    'travel': float(np.abs(r['seat_travel.displacement']).max())}
        return self._random_road(values)

    def _speed_spectra(self, model, v_kmh: float):
        """Freq (Hz), output PSDs (n_freq, 2: location acceleration, seat travel) at one speed."""
        gd0 = road_class_by_letter(self.road_class).displacement_psd_n0
        names = [f'{self.location}.acceleration', 'seat_travel.displacement']
        speed = v_kmh / 3.6
        freq = np.geomspace(DEFAULT_BAND[0] * speed, DEFAULT_BAND[1] * speed, self.n_freq)
        h = road_response(model, freq, self.lags(v_kmh), names)
        s_road = displacement_psd(freq / speed, gd0) / speed
        return freq, np.abs(h) ** 2 * s_road[:, None]

    def acceleration_psd(self, values: dict[str, float],
                         speed_kmh: float) -> tuple[np.ndarray, np.ndarray]:
        """Freq (Hz) and one-sided PSD ((m/s^2)^2/Hz) of the location acceleration, iso8608."""
        freq, psd = self._speed_spectra(self.model(values), speed_kmh)
        return freq, psd[:, 0]

    def _random_road(self, values: dict[str, float]) -> dict[str, float]:
        model = self.model(values)
        aw, rms, power, travel = [], [], [], []
        for v_kmh in self.speeds_kmh:
            freq, psd = self._speed_spectra(model, v_kmh)
            figures = spectrum_figures(freq, psd[:, 0], 'Wk')
            aw.append(figures['weighted_rms_m_s2'])
            rms.append(figures['rms_m_s2'])
            power.append(figures['absorbed_power_w'])
            travel.append(3.0 * math.sqrt(np.trapezoid(psd[:, 1], freq)))
        rms_like = self.aggregate == 'rms'
        agg = (lambda a: float(np.sqrt(np.mean(np.square(a))))) if rms_like \
            else (lambda a: float(np.max(a)))
        # absorbed power is a mean square: the 'rms' aggregate is its plain mean
        power_agg = float(np.mean(power)) if rms_like else float(np.max(power))
        return {'rms_m_s2': agg(rms), 'weighted_rms_m_s2': agg(aw),
                'absorbed_power_w': power_agg, 'weighting': figures['weighting'],
                'travel': float(max(travel)),
                'weighted_rms_per_speed_m_s2': [float(a) for a in aw],
                'rms_per_speed_m_s2': [float(a) for a in rms],
                'absorbed_power_per_speed_w': [float(p) for p in power]}


def road_response(model: VehicleOccupantModel, freq_hz: ArrayLike, lags_s: ArrayLike,
                  outputs: Sequence[str]) -> np.ndarray:
    """H (n_freq, n_out) to one road profile, by modal decomposition of A.

    Equal to ``afv_dynamics.model.freqresp.road_frequency_response`` (tested) but one
    eigen-decomposition per model instead of one solve per frequency.
    """
    rows = model.output_indices(outputs)
    c, d = model.C[rows], model.D[rows]
    n_w = len(lags_s)
    lam, vec = np.linalg.eig(model.A)
    vinv = np.linalg.inv(vec)
    s = 2j * np.pi * np.asarray(freq_hz, dtype=float)
    delay = np.exp(-s[:, None] * np.asarray(lags_s, float)[None, :])          # (F, 7)
    g_d = vinv @ model.B[:, :n_w]
    g_v = vinv @ model.B[:, n_w:]
    u_d = delay @ g_d.T                                                       # (F, n)
    u_v = delay @ g_v.T
    modal = (u_d + s[:, None] * u_v) / (s[:, None] - lam[None, :])
    direct = delay @ d[:, :n_w].T + s[:, None] * (delay @ d[:, n_w:].T)
    return modal @ (c @ vec).T + direct


# -- optimisation ---------------------------------------------------------------------

def _effective_bounds(problem: ComfortProblem) -> tuple[dict[str, tuple], dict[str, Any]]:
    """The search box: the user's bounds of the design variables with the static-sag lower
    bound on Kp folded in.

    Returns the box and ``bounds_info`` (user box, derived bound, which lower bound of Kp
    is in force).
    """
    user = problem.settings.bounds()
    box = dict(user)
    kp_min = problem.min_seat_stiffness()
    info: dict[str, Any] = {
        'user': {k: list(v) for k, v in user.items()},
        'static_sag_min_seat_stiffness': kp_min,
        'static_sag_applies_to': 'seat suspension (Kp)',
        'seat_stiffness_lower_bound': None}
    if kp_min is None:
        if 'seat_stiffness' in box:
            info['seat_stiffness_lower_bound'] = 'user'
        return box, info
    if 'seat_stiffness' in box:
        low, high = box['seat_stiffness']
        if kp_min > high:
            raise SeatOptError(
                f'static_sag_limit_m: {problem.static_sag_limit_m:g} m needs seat_stiffness >= '
                f'{kp_min:.6g} N/m, above the upper bound of seat_stiffness_bounds_n_per_m '
                f'{high:g}; raise the bound or the limit (0 disables it)')
        if kp_min > low:
            box['seat_stiffness'] = (kp_min, high)
            info['seat_stiffness_lower_bound'] = 'static_sag_limit'
        else:
            info['seat_stiffness_lower_bound'] = 'user'
    else:
        nominal = problem.nominal()
        if nominal['seat_stiffness'] < kp_min:
            sag = problem.static_sag(nominal)['seat_suspension']
            raise SeatOptError(
                f'static_sag_limit_m: the fixed seat_stiffness {nominal["seat_stiffness"]:g} '
                f'N/m of preset {problem.preset!r} sags {sag:.4g} m, above '
                f'{problem.static_sag_limit_m:g} m; optimise seat_stiffness too or relax the '
                f'limit (0 disables it)')
    return box, info


def _active_bounds(values: dict[str, float], box: dict[str, tuple],
                   info: dict[str, Any]) -> dict[str, str | None]:
    """Per variable: None (interior) or which bound it sits on ('lower (user)',
    'lower (static_sag_limit)', 'upper (user)'), within BOUND_TOLERANCE of the log10 width
    of the box (the nearer bound wins in a box narrower than twice the tolerance).
    """
    out: dict[str, str | None] = {}
    for name, (low, high) in box.items():
        v = values[name]
        tol = BOUND_TOLERANCE * math.log10(high / low)
        to_low, to_high = math.log10(v / low), math.log10(high / v)
        if to_low <= tol and to_low <= to_high:
            source = (info['seat_stiffness_lower_bound'] if name == 'seat_stiffness'
                      else 'user')
            out[name] = f'lower ({source})'
        elif to_high <= tol:
            out[name] = 'upper (user)'
        else:
            out[name] = None
    return out


def _before_after(problem: ComfortProblem, nominal: dict[str, Any],
                  best: dict[str, Any]) -> dict[str, Any]:
    d = problem.describe()
    context = {'road': problem.road, 'preset': problem.preset, 'base': None,
               'model': '14-dof vehicle-occupant',
               'speed_kmh': d.get('speed_kmh', d.get('speeds_kmh')),
               'figures_from': 'record (time domain)' if problem.road == 'paper-track'
               else 'spectrum (frequency domain; no peak, VDV or MTVV)'}
    return before_after_block(nominal, best, context, d['location'], ('nominal', 'optimum'))


def comfort_series(problem: ComfortProblem, nominal: dict[str, float],
                   best: dict[str, float]) -> dict[str, Any]:
    """Curves of the before/after plot: time histories of the location acceleration on the
    paper track, or its PSD at the speed of the largest nominal a_w on the random road.
    """
    quantity = f'{problem.location}.acceleration'
    if problem.road == 'paper-track':
        before, after = problem.time_response(nominal), problem.time_response(best)
        return {'t': before['t'], 'xlabel': 'time (s)',
                'ylabel': f'{problem.location} acceleration (m/s$^2$)',
                'curves': {'nominal seat (Fig. 8a)': before[quantity],
                           'comfort optimum (Fig. 9)': after[quantity]},
                'title': f'14-dof {problem.location} acceleration, paper track '
                         f'{problem.speed_kmh:g} km/h, {problem.preset}'}
    per_speed = problem.evaluate(nominal)['weighted_rms_per_speed_m_s2']
    v = problem.speeds_kmh[int(np.argmax(per_speed))]
    freq, before = problem.acceleration_psd(nominal, v)
    _, after = problem.acceleration_psd(best, v)
    return {'t': freq, 'xlabel': 'frequency (Hz)', 'log': True,
            'ylabel': f'{problem.location} acceleration PSD ((m/s$^2$)$^2$/Hz)',
            'curves': {'nominal seat': before, 'comfort optimum': after},
            'title': f'14-dof {problem.location} acceleration PSD, ISO 8608 class '
                     f'{problem.road_class} at {v:g} km/h, {problem.preset}'}


def _recorder(history: list, monitor: Monitor):
    def callback(intermediate_result):
        history.append((len(history) + 1, float(intermediate_result.fun)))
        monitor.generation()
    return callback


class _Evaluations:
    """The problem's figures at points ``z`` (log10 of the design variables), cached.

    Remembers the best feasible evaluation and tells ``monitor`` about each new one.
    """

    def __init__(self, problem: ComfortProblem, box: dict[str, tuple], monitor: Monitor) -> None:
        self.problem, self.box, self.monitor = problem, box, monitor
        self.variables = problem.settings.variables
        self.low = np.log10([box[v][0] for v in self.variables])
        self.high = np.log10([box[v][1] for v in self.variables])
        self.nominal = problem.nominal()
        self.limit = problem.travel_limit_m
        self.cache: dict[tuple, dict] = {}
        self.best_feasible: list = []           # [a_w, z] of the best feasible evaluation

    def values_of(self, z) -> dict[str, float]:
        # clipped again in linear space: 10**log10(b) may miss the bound b by an ulp
        z = np.clip(np.asarray(z, float), self.low, self.high)
        box = self.box
        return {**self.nominal, **{v: min(max(float(10 ** zi), box[v][0]), box[v][1])
                                   for v, zi in zip(self.variables, z, strict=True)}}

    def __call__(self, z) -> dict:
        key = tuple(np.round(np.asarray(z, float), 12))
        if key not in self.cache:
            figures = self.cache[key] = self.problem.evaluate(self.values_of(z))
            feasible = figures['travel'] <= self.limit
            aw = figures['weighted_rms_m_s2']
            if feasible and (not self.best_feasible or aw < self.best_feasible[0]):
                self.best_feasible[:] = [aw, np.array(z, float)]
            self.monitor.evaluated(1, aw if feasible else None)
        return self.cache[key]

    def objective(self, z) -> float:
        return self(z)['weighted_rms_m_s2']

    def travel(self, z) -> float:
        return self(z)['travel']

    def travel_constraint(self) -> optimize.NonlinearConstraint:
        return optimize.NonlinearConstraint(self.travel, -np.inf, self.limit)

    def better_seen(self, z_best: np.ndarray) -> np.ndarray:
        """``z_best``, or the best feasible point evaluated on the way if that is better."""
        if self.best_feasible and (self(z_best)['travel'] > self.limit
                                   or self.best_feasible[0] < self.objective(z_best)):
            return self.best_feasible[1]
        return z_best


def _search(ev: _Evaluations, settings: ComfortRequest, history: list,
            monitor: Monitor) -> np.ndarray:
    """Seeded differential evolution over the log10 box (constraint by feasibility rules)."""
    monitor.stage('search', 'a_w (m/s^2)')
    de = optimize.differential_evolution(
        ev.objective, list(zip(ev.low, ev.high, strict=True)),
        constraints=[ev.travel_constraint()],
        seed=settings.seed, popsize=settings.population, maxiter=settings.generations,
        tol=1e-6, polish=False, init='latinhypercube', callback=_recorder(history, monitor))
    return np.asarray(de.x, float)


def _polish(ev: _Evaluations, z_best: np.ndarray, monitor: Monitor) -> np.ndarray:
    """COBYQA from the search's optimum; its point if feasible and no worse."""
    monitor.stage('polish')
    res = optimize.minimize(ev.objective, z_best, method='COBYQA',
                            bounds=optimize.Bounds(ev.low, ev.high),
                            constraints=[ev.travel_constraint()],
                            options={'maxfev': 60 * len(ev.variables)})
    polished = ev(res.x)
    if (polished['travel'] <= ev.limit
            and polished['weighted_rms_m_s2'] <= ev.objective(z_best)):
        return np.asarray(res.x, float)
    return z_best


def _comfort_result(problem: ComfortProblem, ev: _Evaluations, z_best: np.ndarray,
                    bounds_info: dict[str, Any], history: list) -> dict[str, Any]:
    """The JSON-ready result of :func:`optimise_comfort` for the chosen point ``z_best``."""
    nominal, limit, box = ev.nominal, ev.limit, ev.box
    best_values = ev.values_of(z_best)
    best = ev(z_best)
    base = problem.evaluate(nominal)
    improvement = 100.0 * (base['weighted_rms_m_s2'] - best['weighted_rms_m_s2']) \
        / base['weighted_rms_m_s2']
    sag_best, sag_nominal = problem.static_sag(best_values), problem.static_sag(nominal)
    sag_limit = problem.static_sag_limit_m

    def sag_ok(sag: dict[str, float]) -> bool:
        return not sag_limit or sag['seat_suspension'] <= sag_limit

    return {
        'method': 'comfort', **problem.describe(),
        'variables': list(ev.variables),
        # headline Ks, Cs of the comfort method: the seat suspension (Kp, Cp)
        'Ks': best_values['seat_stiffness'], 'Cs': best_values['seat_damping'],
        'seat_stiffness': best_values['seat_stiffness'],
        'seat_damping': best_values['seat_damping'],
        'cushion_stiffness': best_values['cushion_stiffness'],
        'cushion_damping': best_values['cushion_damping'],
        **{SYMBOLS[k]: best_values[k] for k in VARIABLE_NAMES},
        'objective': best['weighted_rms_m_s2'], 'objective_name': 'Wk-weighted r.m.s. (m/s^2)',
        'feasible': bool(best['travel'] <= limit * (1 + 1e-9) and sag_ok(sag_best)),
        'static_sag_m': sag_best,
        'figures': dict(best),
        'nominal': {**nominal, 'figures': dict(base), 'static_sag_m': sag_nominal,
                    'feasible': bool(base['travel'] <= limit and sag_ok(sag_nominal))},
        'improvement_percent': improvement,
        'before_after': _before_after(problem, base, best),
        'bounds': {k: list(v) for k, v in box.items()}, 'bounds_info': bounds_info,
        'active_bounds': _active_bounds(best_values, box, bounds_info),
        'active_bounds_tolerance': BOUND_TOLERANCE, 'seed': problem.settings.seed,
        'note': 'Ks, Cs = seat suspension Kp, Cp (seat_stiffness, seat_damping); the cushion '
                'Kth, Cth are cushion_stiffness, cushion_damping. static_sag_limit_m applies '
                'to the seat suspension sag (m_occupant + m_seat) g / Kp; the cushion sag '
                'm_occupant g / Kth is reported only.',
        'n_evaluations': len(ev.cache), 'history': [{'generation': g, 'best': b}
                                                    for g, b in history],
    }


def optimise_comfort(problem: ComfortProblem, *, polish: bool = True,
                     monitor: Monitor | None = None) -> dict[str, Any]:
    """Minimise a_w subject to travel <= limit; returns a JSON-ready result dict.

    The design variables, bounds, seed and budget are the problem's settings. The result
    is the best feasible seat evaluated (the search's optimum, unless an evaluation on the
    way was better), or the search's least-violating one when none was feasible.
    ``monitor`` sees every evaluation (with its a_w when feasible) and generation.
    """
    monitor = monitor if monitor is not None else Monitor()
    box, bounds_info = _effective_bounds(problem)
    ev = _Evaluations(problem, box, monitor)
    history: list[tuple[int, float]] = []
    z_best = _search(ev, problem.settings, history, monitor)
    if polish:
        z_best = _polish(ev, z_best, monitor)
    return _comfort_result(problem, ev, ev.better_seen(z_best), bounds_info, history)


def pareto_front(problem: ComfortProblem, *, monitor: Monitor | None = None) -> dict[str, Any]:
    """a_w against seat travel, pymoo NSGA-II (log10 variables); points sorted by travel.

    Population, generations and seed are the problem's settings (``pareto_population``,
    ``pareto_generations``, ``seed``).
    """
    # Deferred: pymoo takes ~0.5 s to import and only an NSGA-II run needs it.
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.callback import Callback
    from pymoo.core.problem import ElementwiseProblem
    from pymoo.optimize import minimize

    settings = problem.settings
    monitor = monitor if monitor is not None else Monitor()
    variables = settings.variables
    box, _ = _effective_bounds(problem)
    low = np.log10([box[v][0] for v in variables])
    high = np.log10([box[v][1] for v in variables])
    nominal = problem.nominal()

    def values_of(z) -> dict[str, float]:
        return {**nominal, **{v: min(max(float(10 ** zi), box[v][0]), box[v][1])
                              for v, zi in zip(variables, z, strict=True)}}

    class _Front(ElementwiseProblem):
        def __init__(self) -> None:
            super().__init__(n_var=len(variables), n_obj=2, xl=low, xu=high)

        def _evaluate(self, z, out, *args, **kwargs):
            e = problem.evaluate(values_of(z))
            monitor.evaluated(1)       # another problem: no candidate for the best a_w
            out['F'] = [e['weighted_rms_m_s2'], e['travel']]

    class _Generations(Callback):
        def notify(self, algorithm):
            monitor.generation()

    monitor.stage('pareto')
    res = minimize(_Front(), NSGA2(pop_size=settings.pareto_population),
                   ('n_gen', settings.pareto_generations), seed=settings.seed,
                   callback=_Generations(), verbose=False)
    order = np.argsort(res.F[:, 1])
    points = []
    for i in order:
        values = values_of(res.X[i])
        points.append({**{v: values[v] for v in variables},
                       'static_sag_m': problem.static_sag(values)['seat_suspension'],
                       'weighted_rms_m_s2': float(res.F[i, 0]),
                       'travel': float(res.F[i, 1])})
    return {'method': 'comfort-pareto', **problem.describe(), 'variables': list(variables),
            'points': points, 'bounds': {k: list(v) for k, v in box.items()},
            'seed': settings.seed, 'population': settings.pareto_population,
            'generations': settings.pareto_generations}
