"""Ride-limiting speeds (NRMM's method) of the 14-dof model (plain numpy/scipy, no rclpy).

* random terrain (:mod:`.random_road`): the speed at which the seat's average absorbed
  power reaches 6 W, or its ISO 2631-1 Wk-weighted r.m.s. a given a_w, on an ISO 8608 road
  (class A-H at its geometric mean, or a given r.m.s. elevation), in the frequency domain;
* discrete obstacle (:mod:`.obstacle`): the speed at which the low-passed peak seat
  acceleration over a half-round reaches 2.5 g, by time-domain runs.

Both scan a speed grid and bisect the first crossing (:mod:`.scan`). A case is a small
frozen dataclass (:class:`RandomRoadCase`, :class:`ObstacleCase`) and :func:`ride_limit` a
pure function of it: a sweep can send cases to worker processes; each process caches the
vehicle's responses (:mod:`.vehicle`).

Lives in afv_ride, the one package that depends on both the road profiles (afv_terrain)
and the vehicle model (afv_dynamics); afv_terrain knows nothing of the model.

The names load their module on first use (PEP 562, :mod:`afv_interfaces.lazy`): the CLI's
parsers read the light submodules (``criteria``, ``seat_settings``) without scipy.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

from afv_interfaces.lazy import lazy_exports

if TYPE_CHECKING:
    from .obstacle import ObstacleCase
    from .random_road import RandomRoadCase
    from .scan import LimitResult

__all__, _getattr, __dir__ = lazy_exports(__name__, {
    '.criteria': ('CRITERIA', 'INCH', 'STANDARD_GRAVITY', 'Criterion', 'RideLimitError',
                  'parse_criterion'),
    '.obstacle': ('ObstacleCase', 'ObstacleRecord', 'ObstacleRun', 'PeakFilter',
                  'obstacle_limit', 'obstacle_record'),
    '.random_road': ('RandomRoad', 'RandomRoadCase', 'RandomRoadFigures', 'random_road_figures',
                     'random_road_limit', 'seat_spectrum'),
    '.scan': ('AT_LOWEST', 'CROSSED', 'NOT_REACHED', 'LimitResult', 'SpeedScan', 'find_limit'),
    '.vehicle': ('DisplacementSystem', 'VehicleSpec'),
})
__all__ = [*__all__, 'ride_limit']
__getattr__ = _getattr


def ride_limit(case: RandomRoadCase | ObstacleCase) -> LimitResult:
    """The ride-limiting speed of one case (dispatch on its type)."""
    from .criteria import RideLimitError
    from .obstacle import ObstacleCase, obstacle_limit
    from .random_road import RandomRoadCase, random_road_limit
    if isinstance(case, ObstacleCase):
        return obstacle_limit(case)
    if isinstance(case, RandomRoadCase):
        return random_road_limit(case)
    raise RideLimitError(f'ride_limit: expected a RandomRoadCase or an ObstacleCase, got '
                         f'{type(case).__name__}')
