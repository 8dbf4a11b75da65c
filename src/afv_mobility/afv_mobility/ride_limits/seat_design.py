"""Seat design for the ride limit: the seat suspension that lets the crew ride fastest.

``afv-ride seat-opt ride-limit`` (a :class:`~.seat_settings.RideLimitRequest`, which
owns every default, unit and range): the seat suspension stiffness Kp and damping Cp (the
crew seat's ``Ks``, ``Cs`` of the result) that MAXIMISE the ride-limiting speed of
:func:`~afv_mobility.ride_limits.ride_limit` on an ISO 8608 random road (NRMM's 6 W of average
absorbed power by default, or an ISO 2631-1 a_w), under the comfort method's two limits:

* static sag of the seat suspension, (m_occupant + m_seat) g / Kp <= ``static_sag_limit_m``
  (0 disables it): imposed exactly as a lower bound on Kp, folded into the user's Kp bounds
  by the comfort method's own functions (:mod:`afv_seat_opt.comfort_opt`), which also say
  which bound a result sits on;
* dynamic seat travel: 3 sigma of |Yp - floor| (the comfort method's measure on a random
  road; a Gaussian response exceeds it 0.3 % of the time) <= ``travel_limit_m``, taken at
  the speed the crew rides: the ride-limiting speed, or the highest speed of the scan when
  the limit is not reached in it (the lowest when it is exceeded there already). Same road,
  same spectral grid as the limit.

Each seat's score (``score_kmh``, maximised) is its ride-limiting speed when the scan
crosses the limit. A seat that never reaches the limit in the scan scores the highest speed
times limit / (the largest value of the scan), and one already over it at the lowest speed
the lowest speed times limit / (its value there): the speed at which the value would reach
the limit if it grew in proportion with the speed (absorbed power on a w = 2 road roughly
does). It is not reported as a speed: it ranks the seats that the scan cannot tell apart by
their margin to the limit, above (below) every seat that crosses it, so that on a smooth
road the search still finds the seat furthest below the limit (``reached`` says which it
is; raise ``highest_kmh`` up to the terrain's 150 km/h to find the speed). The search
runs on log10 Kp, log10 Cp (they span decades) with scipy's seeded differential evolution
(the travel limit by feasibility rules, as the comfort method) and a COBYQA polish; the
result is the best feasible seat evaluated (the search's own, least violating one when none
is: ``feasible`` false), and the preset's seat is evaluated the same way for the
before/after. Frequency domain throughout: no record, no seed for the road.

Lives in afv_ride (it needs the ride-limit code); the constraint functions are afv_seat_opt's.
"""
from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from scipy import optimize
from threadpoolctl import threadpool_limits

from afv_dynamics.model.freqresp import FrequencyResponse
from afv_seat_opt.comfort_opt import (
    BOUND_TOLERANCE,
    SYMBOLS,
    ComfortProblem,
    _active_bounds,
    _effective_bounds,
)
from afv_seat_opt.progress import Monitor
from afv_seat_opt.settings import ComfortRequest
from afv_terrain.wheels import speed_from_kmh

from . import ride_limit
from .criteria import parse_criterion
from .random_road import RandomRoad, RandomRoadCase, random_road_figures, spatial_grid
from .scan import AT_LOWEST, CROSSED, LimitResult, SpeedScan
from .seat_settings import RideLimitRequest
from .vehicle import VehicleSpec

__all__ = ['SEAT_TRAVEL', 'TRAVEL_SIGMAS', 'RideLimitSeatProblem', 'optimise_ride_limit']

SEAT_TRAVEL = 'seat_travel.displacement'
#: The travel measure of the comfort method on a random road: 3 sigma of |Yp - floor|.
TRAVEL_SIGMAS = 3.0
#: Relative slack of the limits in the ``feasible`` flags (the comfort method's).
LIMIT_SLACK = 1e-9
VARIABLES = ('seat_stiffness', 'seat_damping')


@functools.lru_cache(maxsize=64)
def _travel_response(spec: VehicleSpec) -> FrequencyResponse:
    """Seat travel per unit road displacement at each wheel (cached per process, per seat)."""
    return FrequencyResponse.of_model(spec.model(), [SEAT_TRAVEL])


class RideLimitSeatProblem:
    """What the request asks (road, criterion, scan, limits, bounds) and how a seat is scored.

    ``labels`` maps setting names to the CLI's option names, for the errors.
    """

    def __init__(self, request: RideLimitRequest | None = None,
                 labels: Mapping[str, str] | None = None) -> None:
        self.request = request if request is not None else RideLimitRequest()
        self.labels = dict(labels or {})
        r = self.request
        if r.rms_elevation_m is not None:
            self.road = RandomRoad.from_rms(r.rms_elevation_m,
                                            label=self._label('rms_elevation_m'))
        else:
            self.road = RandomRoad.from_class(r.road_class)
        self.criterion = parse_criterion(r.criterion, self._label('criterion'))
        self.scan = SpeedScan(r.lowest_kmh, r.highest_kmh, r.step_kmh, r.tolerance_kmh)
        self.case(VehicleSpec(preset=r.preset)).validate(self.labels)
        # The comfort method's view of the same seat: its static-sag and bound functions.
        self.comfort = ComfortProblem(ComfortRequest(
            preset=r.preset, road='iso8608', road_class=r.road_class,
            travel_limit_m=r.travel_limit_m, static_sag_limit_m=r.static_sag_limit_m,
            variables=VARIABLES,
            seat_stiffness_bounds_n_per_m=r.seat_stiffness_bounds_n_per_m,
            seat_damping_bounds_n_s_per_m=r.seat_damping_bounds_n_s_per_m))
        self.box, self.bounds_info = _effective_bounds(self.comfort)

    def _label(self, name: str) -> str:
        return self.labels.get(name, name)

    @property
    def travel_limit_m(self) -> float:
        return self.request.travel_limit_m

    @property
    def static_sag_limit_m(self) -> float:
        return self.request.static_sag_limit_m

    def nominal(self) -> dict[str, float]:
        """The preset's seat suspension Kp, Cp."""
        values = self.comfort.nominal()
        return {name: values[name] for name in VARIABLES}

    def vehicle(self, values: Mapping[str, float]) -> VehicleSpec:
        return VehicleSpec(preset=self.request.preset,
                           seat_stiffness=float(values['seat_stiffness']),
                           seat_damping=float(values['seat_damping']))

    def case(self, vehicle: VehicleSpec) -> RandomRoadCase:
        return RandomRoadCase(vehicle=vehicle, road=self.road, criterion=self.criterion,
                              scan=self.scan, points=self.request.points)

    def riding_speed_kmh(self, result: LimitResult) -> float:
        """The speed the crew rides: the limit, or the top (bottom) of the scan."""
        if result.outcome == CROSSED:
            return float(result.ride_limiting_speed_kmh)
        return float(self.scan.lowest_kmh if result.outcome == AT_LOWEST
                     else self.scan.highest_kmh)

    def score_kmh(self, result: LimitResult) -> float:
        """What the search maximises (module docstring): the limit, else an extrapolation."""
        limit = self.criterion.limit
        if result.outcome == CROSSED:
            return float(result.ride_limiting_speed_kmh)
        if result.outcome == AT_LOWEST:
            return float(self.scan.lowest_kmh * limit / result.value[0])
        return float(self.scan.highest_kmh * limit / max(result.value))

    def travel_m(self, vehicle: VehicleSpec, speed_kmh: float) -> float:
        """3 sigma of the seat travel |Yp - floor| (m) on the road at ``speed_kmh``."""
        speed = speed_from_kmh(speed_kmh)
        n = spatial_grid(self.road, self.request.points)
        freq = n * speed
        h = _travel_response(vehicle).road(freq, vehicle.wheel_offsets_m() / speed)[:, 0]
        psd = (h.real ** 2 + h.imag ** 2) * self.road.psd(n) / speed
        return TRAVEL_SIGMAS * math.sqrt(float(np.trapezoid(psd, freq)))

    def static_sag_m(self, values: Mapping[str, float]) -> float:
        """(m_occupant + m_seat) g / Kp (m), the comfort method's."""
        return self.comfort.static_sag({**self.comfort.nominal(), **values})['seat_suspension']

    def evaluate(self, values: Mapping[str, float]) -> dict[str, Any]:
        """The seat's ride limit, score, riding speed, travel there and sag, JSON-ready."""
        vehicle = self.vehicle(values)
        result = ride_limit(self.case(vehicle))
        riding = self.riding_speed_kmh(result)
        travel = self.travel_m(vehicle, riding)
        sag = self.static_sag_m(values)
        sag_limit = self.static_sag_limit_m
        travel_ok = travel <= self.travel_limit_m * (1 + LIMIT_SLACK)
        sag_ok = not sag_limit or sag <= sag_limit * (1 + LIMIT_SLACK)
        figures = random_road_figures(vehicle, self.road, riding, self.request.points)
        return {
            'seat_stiffness': float(values['seat_stiffness']),
            'seat_damping': float(values['seat_damping']),
            'ride_limiting_speed_kmh': result.ride_limiting_speed_kmh,
            'reached': result.reached, 'outcome': result.outcome, 'reason': result.reason,
            'value_at_limit': result.value_at_limit,
            'bracket_kmh': None if result.bracket_kmh is None else list(result.bracket_kmh),
            'riding_speed_kmh': riding, 'score_kmh': self.score_kmh(result),
            'absorbed_power_w': figures.absorbed_power_w,
            'weighted_rms_m_s2': figures.weighted_rms_m_s2,
            'constraints': {
                'travel_m': travel, 'travel_limit_m': self.travel_limit_m,
                'travel_speed_kmh': riding, 'travel_within_limit': bool(travel_ok),
                'static_sag_m': sag, 'static_sag_limit_m': sag_limit,
                'static_sag_within_limit': bool(sag_ok)},
            'feasible': bool(travel_ok and sag_ok),
            'scan': {'speed_kmh': list(result.speed_kmh), 'value': list(result.value),
                     'unit': self.criterion.unit},
        }

    def describe(self) -> dict[str, Any]:
        r = self.request
        return {'preset': r.preset, 'road': self.road.describe(),
                'criterion': self.criterion.to_dict(), 'scan_settings': self.scan.to_dict(),
                'points': r.points, 'domain': 'frequency',
                'travel_limit_m': r.travel_limit_m, 'static_sag_limit_m': r.static_sag_limit_m,
                'travel': f'{TRAVEL_SIGMAS:g} sigma |Yp - floor| at the riding speed: the '
                          'ride-limiting speed, or the top of the scan when not reached'}


def optimise_ride_limit(request: RideLimitRequest | RideLimitSeatProblem | None = None, *,
                        polish: bool = True, monitor: Monitor | None = None,
                        labels: Mapping[str, str] | None = None) -> dict[str, Any]:
    """Maximise the ride-limiting speed over Kp, Cp; a JSON-ready result (module docstring).

    ``monitor`` sees every evaluation (with minus the score of a feasible seat, the
    objective minimised) and every generation; ``labels`` name the CLI's options in errors.
    """
    problem = (request if isinstance(request, RideLimitSeatProblem)
               else RideLimitSeatProblem(request, labels))
    monitor = monitor if monitor is not None else Monitor()
    # One BLAS thread: each evaluation multiplies 28 x 28 matrices, where BLAS threads only
    # spin against each other (an evaluation ran ~4x slower with two threads on 2 cores).
    with threadpool_limits(limits=1, user_api='blas'):
        return _optimise(problem, polish, monitor)


def _optimise(problem: RideLimitSeatProblem, polish: bool, monitor: Monitor) -> dict[str, Any]:
    settings = problem.request
    box = problem.box
    low = np.log10([box[v][0] for v in VARIABLES])
    high = np.log10([box[v][1] for v in VARIABLES])
    cache: dict[tuple, dict[str, Any]] = {}
    best_feasible: list = []            # [score, z] of the best feasible evaluation

    def values_of(z) -> dict[str, float]:
        # clipped again in linear space: 10**log10(b) may miss the bound b by an ulp
        z = np.clip(np.asarray(z, float), low, high)
        return {v: min(max(float(10 ** zi), box[v][0]), box[v][1])
                for v, zi in zip(VARIABLES, z, strict=True)}

    def ev(z) -> dict[str, Any]:
        key = tuple(np.round(np.asarray(z, float), 12))
        if key not in cache:
            seat = cache[key] = problem.evaluate(values_of(z))
            feasible = seat['constraints']['travel_within_limit']
            if feasible and (not best_feasible or seat['score_kmh'] > best_feasible[0]):
                best_feasible[:] = [seat['score_kmh'], np.array(z, float)]
            monitor.evaluated(1, -seat['score_kmh'] if feasible else None)
        return cache[key]

    def objective(z) -> float:
        return -ev(z)['score_kmh']

    def travel(z) -> float:
        return ev(z)['constraints']['travel_m']

    history: list[dict[str, Any]] = []

    def generation(intermediate_result) -> None:
        history.append({'generation': len(history) + 1,
                        'best_score_kmh': -float(intermediate_result.fun)})
        monitor.generation()

    limit = problem.travel_limit_m
    monitor.stage('search', '-score (km/h)')
    de = optimize.differential_evolution(
        objective, list(zip(low, high, strict=True)),
        constraints=[optimize.NonlinearConstraint(travel, -np.inf, limit)],
        seed=settings.seed, popsize=settings.population, maxiter=settings.generations,
        tol=1e-6, polish=False, init='latinhypercube', callback=generation)
    z_best = np.asarray(de.x, float)
    if polish:
        monitor.stage('polish')
        res = optimize.minimize(objective, z_best, method='COBYQA',
                                bounds=optimize.Bounds(low, high),
                                constraints=[optimize.NonlinearConstraint(travel, -np.inf,
                                                                          limit)],
                                options={'maxfev': 60 * len(VARIABLES)})
        if travel(res.x) <= limit and objective(res.x) <= objective(z_best):
            z_best = np.asarray(res.x, float)
    if best_feasible and (travel(z_best) > limit or best_feasible[0] > -objective(z_best)):
        z_best = best_feasible[1]
    best = ev(z_best)
    best_values = values_of(z_best)
    monitor.stage('before/after')
    nominal = problem.evaluate(problem.nominal())
    before, after = nominal['ride_limiting_speed_kmh'], best['ride_limiting_speed_kmh']
    improvement = None if before is None or after is None else after - before
    return {
        'method': 'ride-limit', **problem.describe(),
        'variables': list(VARIABLES),
        # headline Ks, Cs: the crew seat's suspension Kp, Cp (as the comfort method)
        'Ks': best_values['seat_stiffness'], 'Cs': best_values['seat_damping'],
        'seat_stiffness': best_values['seat_stiffness'],
        'seat_damping': best_values['seat_damping'],
        **{SYMBOLS[k]: best_values[k] for k in VARIABLES},
        'ride_limiting_speed_kmh': after, 'reached': best['reached'],
        'outcome': best['outcome'],
        'objective': -best['score_kmh'],
        'objective_name': '-score (km/h): the ride-limiting speed, negated',
        'feasible': best['feasible'], 'constraints': best['constraints'],
        'absorbed_power_w': best['absorbed_power_w'],
        'optimum': best, 'nominal': nominal,
        'improvement_kmh': improvement,
        'improvement_percent': None if improvement is None else 100.0 * improvement / before,
        'bounds': {k: list(v) for k, v in box.items()}, 'bounds_info': problem.bounds_info,
        'active_bounds': _active_bounds(best_values, box, problem.bounds_info),
        'active_bounds_tolerance': BOUND_TOLERANCE, 'seed': settings.seed,
        'note': 'Ks, Cs = seat suspension Kp, Cp (seat_stiffness, seat_damping); the cushion '
                'keeps the preset values. score_kmh is the ride-limiting speed when reached; '
                'otherwise an extrapolation that ranks seats by their margin to the limit '
                '(reached: false, see ride_limiting_speed_kmh: null).',
        'n_evaluations': len(cache), 'history': history,
    }
