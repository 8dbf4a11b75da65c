"""The ``ride-limit`` request of ``afv-ride seat-opt``: typed settings, one source of defaults.

Built on the seat optimiser's settings (:mod:`afv_seat_opt.settings`: the comfort method's
travel and sag limits, bounds and search budget are the same objects) and on the ride-limit
core's own defaults (the speed scan, :class:`~.scan.SpeedScan`; the criteria,
:data:`~.criteria.CRITERIA`; the terrain's speed range). It lives here, not in afv_seat_opt,
because afv_seat_opt may not import afv_mobility; the seat_optimiser node does not offer it.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from afv_interfaces.specs import Settings, SpecError, same_setting, setting
from afv_seat_opt.settings import (
    COMFORT_BOUND_FIELDS,
    ROAD_CLASSES,
    ComfortRequest,
    RoadSettings,
    check_bound_pairs,
    default_of,
)
from afv_terrain.run import LIMITS

from .criteria import CRITERIA
from .scan import SpeedScan

#: The ride-limit seat design's bounds by design variable.
RIDE_LIMIT_BOUND_FIELDS = {name: COMFORT_BOUND_FIELDS[name]
                           for name in ('seat_stiffness', 'seat_damping')}
#: The criteria of random terrain (the obstacle's peak-g aside).
RIDE_LIMIT_CRITERIA = tuple(name for name, kind in CRITERIA.items() if kind.terrain == 'random')
_SCAN = SpeedScan()


@dataclass(frozen=True)
class RideLimitRequest(Settings):
    """Ride limit (beyond the paper, NRMM's method): the seat suspension Kp, Cp that maximise
    the ride-limiting speed on an ISO 8608 random road, the speed at which the seat's
    average absorbed power reaches 6 W (or a_w a given ISO 2631-1 limit).

    Under the comfort method's limits, with its defaults: the dynamic seat travel (3 sigma of
    |Yp - floor| at the speed the crew rides, the ride-limiting speed) <= travel_limit_m and
    the static sag (m_occupant + m_seat) g / Kp <= static_sag_limit_m. Frequency domain, exact
    for a stationary Gaussian road and the linear model. Runs in afv-ride only (its core is
    afv_mobility.ride_limits.seat_design); the seat_optimiser node does not offer it.
    """

    method: ClassVar[str] = 'ride-limit'
    parameter_namespace: ClassVar[str] = 'ride_limit'
    summary: ClassVar[str] = ('Kp, Cp maximising the 6 W absorbed-power ride-limiting speed on '
                              'a random road under travel and static-sag limits')

    preset: str = setting(
        default_of(RoadSettings, 'preset'), "14-dof model parameters: 'paper', 'plausible' "
        '(ERRATA 8) or a YAML file')
    road_class: str = setting(default_of(RoadSettings, 'road_class'), 'ISO 8608 class of the '
                              'random road (at its geometric mean)', choices=ROAD_CLASSES)
    rms_elevation_m: float | None = setting(
        None, 'r.m.s. elevation of the road over the ISO 8608 band (w = 2), instead of '
        'road_class', unit='m', above=0.0, maximum=1.0)
    criterion: str = setting(
        RIDE_LIMIT_CRITERIA[0], "what limits the speed, NAME[:LIMIT]: 'absorbed-power[:W]' "
        "(NRMM's 6 W) or 'aw[:m/s2]' (ISO 2631-1 Wk-weighted r.m.s.)")
    lowest_kmh: float = setting(_SCAN.lowest_kmh, 'lowest speed of the scan', unit='km/h',
                                above=0.0)
    highest_kmh: float = setting(LIMITS['speed_kmh'].spec.maximum, 'highest speed of the scan (the '
                                 "terrain's highest)", unit='km/h', above=0.0)
    step_kmh: float = setting(_SCAN.step_kmh, 'step of the speed scan', unit='km/h', above=0.0)
    tolerance_kmh: float = setting(_SCAN.tolerance_kmh, 'width to which the first crossing is '
                                   'bisected', unit='km/h', above=0.0)
    points: int = setting(500, 'spatial frequencies of the integration grid over the band '
                          '(the ride-limit default is 2000; fewer keep the search fast)',
                          minimum=16, maximum=200000)
    travel_limit_m: float = same_setting(ComfortRequest, 'travel_limit_m')
    static_sag_limit_m: float = same_setting(ComfortRequest, 'static_sag_limit_m')
    seat_stiffness_bounds_n_per_m: tuple[float, ...] = same_setting(
        ComfortRequest, 'seat_stiffness_bounds_n_per_m')
    seat_damping_bounds_n_s_per_m: tuple[float, ...] = same_setting(
        ComfortRequest, 'seat_damping_bounds_n_s_per_m')
    population: int = same_setting(ComfortRequest, 'population')
    generations: int = same_setting(ComfortRequest, 'generations')
    seed: int = same_setting(ComfortRequest, 'seed')

    def check_together(self) -> None:
        check_bound_pairs(self, RIDE_LIMIT_BOUND_FIELDS)
        name = self.criterion.strip().partition(':')[0]
        if name not in RIDE_LIMIT_CRITERIA:
            raise SpecError(f'criterion: expected NAME[:LIMIT] with NAME one of '
                            f'{", ".join(RIDE_LIMIT_CRITERIA)} (random terrain), got '
                            f'{self.criterion!r}')

    @property
    def variables(self) -> tuple[str, ...]:
        """The design variables: the seat suspension Kp, Cp."""
        return tuple(RIDE_LIMIT_BOUND_FIELDS)

    def bounds(self) -> dict[str, tuple[float, float]]:
        """The search box of the design variables, by variable name."""
        return {name: getattr(self, bound) for name, bound in RIDE_LIMIT_BOUND_FIELDS.items()}


#: Methods whose core lives in afv_ride: ``afv-ride seat-opt`` runs them beside the node's
#: :data:`afv_seat_opt.settings.REQUEST_TYPES`; the seat_optimiser node does not.
AFV_RIDE_REQUEST_TYPES: dict[str, type[Settings]] = {RideLimitRequest.method: RideLimitRequest}
