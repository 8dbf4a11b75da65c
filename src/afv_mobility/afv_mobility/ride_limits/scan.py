"""The speed scan: a grid of speeds, then bisection of the first crossing of the limit.

A criterion need not grow with speed (on random terrain the road's band moves through the
vehicle's resonances as the speed changes, and the wheelbase filters the input: the seven
wheels' lags cancel some wavelengths), so the first speed at which it reaches its limit is
looked for on a grid ``lowest_kmh``, ``lowest_kmh + step_kmh``, ... ``highest_kmh`` and the
bracketing interval is then bisected until it is at most ``tolerance_kmh`` wide. The speed
reported is the linear interpolation of the crossing inside that last interval. A crossing
narrower than one step, between two grid speeds both below the limit, is not seen: the step
is the resolution of the scan.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from afv_terrain.run import LIMITS

from .criteria import Criterion, RideLimitError, check_range

#: At most this many grid speeds in one scan.
MAX_SPEEDS = 2000
#: Outcomes of a scan.
CROSSED, NOT_REACHED, AT_LOWEST = 'crossed', 'not_reached', 'exceeded_at_lowest'


@dataclass(frozen=True)
class SpeedScan:
    """Grid of speeds (km/h) and the width (km/h) to which the crossing is bisected."""

    lowest_kmh: float = 5.0
    highest_kmh: float = 80.0
    step_kmh: float = 5.0
    tolerance_kmh: float = 0.1

    def validate(self, labels: Mapping[str, str] | None = None) -> SpeedScan:
        """Refuse speeds outside the terrain's range (afv_terrain.run.LIMITS) or a bad grid.

        Errors name ``labels[field]`` (the CLI's option names) when given.
        """
        def label(name: str) -> str:
            return (labels or {}).get(name, name)

        speed = LIMITS['speed_kmh']
        low = check_range(speed, self.lowest_kmh, label('lowest_kmh'))
        high = check_range(speed, self.highest_kmh, label('highest_kmh'))
        if not high > low:
            raise RideLimitError(f'{label("highest_kmh")}: expected a highest speed above the '
                                 f'lowest {low:g} km/h, got {high:g}')
        for name in ('step_kmh', 'tolerance_kmh'):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise RideLimitError(f'{label(name)}: expected a number > 0 km/h, got '
                                     f'{value!r}')
        if (high - low) / self.step_kmh + 1 > MAX_SPEEDS:
            raise RideLimitError(f'{label("step_kmh")}: {self.step_kmh:g} km/h makes more '
                                 f'than {MAX_SPEEDS} speeds from {low:g} to {high:g} km/h; '
                                 'take a larger step')
        return self

    def speeds(self) -> np.ndarray:
        """lowest, lowest + step, ... and highest (always included), km/h."""
        count = math.floor((self.highest_kmh - self.lowest_kmh) / self.step_kmh + 1e-9)
        grid = self.lowest_kmh + self.step_kmh * np.arange(count + 1)
        if grid[-1] < self.highest_kmh - 1e-9:
            grid = np.append(grid, self.highest_kmh)
        return grid

    def to_dict(self) -> dict:
        return {'lowest_kmh': self.lowest_kmh, 'highest_kmh': self.highest_kmh,
                'step_kmh': self.step_kmh, 'tolerance_kmh': self.tolerance_kmh}


@dataclass(frozen=True)
class LimitResult:
    """The outcome of a scan: the ride-limiting speed, or why there is none."""

    criterion: Criterion
    reached: bool
    outcome: str                        # CROSSED, NOT_REACHED or AT_LOWEST
    ride_limiting_speed_kmh: float | None
    value_at_limit: float | None
    reason: str | None
    speed_kmh: tuple[float, ...]        # the grid
    value: tuple[float, ...]            # the criterion at each grid speed
    refinement_speed_kmh: tuple[float, ...] = ()
    refinement_value: tuple[float, ...] = ()
    bracket_kmh: tuple[float, float] | None = None
    details: dict = field(default_factory=dict, compare=False)

    def to_dict(self) -> dict:
        return {
            'ride_limiting_speed_kmh': self.ride_limiting_speed_kmh,
            'criterion': self.criterion.to_dict(),
            'value_at_limit': self.value_at_limit,
            'reached': self.reached,
            'outcome': self.outcome,
            'reason': self.reason,
            'bracket_kmh': None if self.bracket_kmh is None else list(self.bracket_kmh),
            'scan': {'speed_kmh': list(self.speed_kmh), 'value': list(self.value),
                     'unit': self.criterion.unit},
            'refinement': {'speed_kmh': list(self.refinement_speed_kmh),
                           'value': list(self.refinement_value)},
        }


def _value(evaluate: Callable[[float], float], speed_kmh: float) -> float:
    value = float(evaluate(float(speed_kmh)))
    if not math.isfinite(value):
        raise RideLimitError(f'the criterion is not finite at {speed_kmh:g} km/h '
                             f'(got {value!r})')
    return value


def find_limit(evaluate: Callable[[float], float], criterion: Criterion,
               scan: SpeedScan) -> LimitResult:
    """Scan ``evaluate(speed_kmh)`` over the grid, then bisect the first crossing.

    The limit is reached where the value is >= ``criterion.limit``.
    """
    limit = criterion.limit
    unit = criterion.unit
    speeds = scan.speeds()
    values = [_value(evaluate, v) for v in speeds]
    grid = {'criterion': criterion, 'speed_kmh': tuple(float(v) for v in speeds),
            'value': tuple(values)}
    if values[0] >= limit:
        return LimitResult(
            reached=False, outcome=AT_LOWEST, ride_limiting_speed_kmh=None,
            value_at_limit=None,
            reason=(f'already at the limit at the lowest speed of the scan: {values[0]:.4g} '
                    f'{unit} >= {limit:g} {unit} at {speeds[0]:g} km/h; the ride-limiting '
                    'speed is lower (lower the lowest speed)'), **grid)
    first = next((i for i, v in enumerate(values) if v >= limit), None)
    if first is None:
        worst = int(np.argmax(values))
        return LimitResult(
            reached=False, outcome=NOT_REACHED, ride_limiting_speed_kmh=None,
            value_at_limit=None,
            reason=(f'not reached up to the highest speed of the scan, {speeds[-1]:g} km/h: '
                    f'at most {values[worst]:.4g} {unit} (at {speeds[worst]:g} km/h) < '
                    f'{limit:g} {unit}'), **grid)
    low, high = float(speeds[first - 1]), float(speeds[first])
    value_low, value_high = values[first - 1], values[first]
    tried_speeds, tried_values = [], []
    while high - low > scan.tolerance_kmh * (1 + 1e-9):
        middle = 0.5 * (low + high)
        value = _value(evaluate, middle)
        tried_speeds.append(middle)
        tried_values.append(value)
        if value >= limit:
            high, value_high = middle, value
        else:
            low, value_low = middle, value
    # value_low < limit <= value_high: the crossing interpolated inside [low, high].
    speed = low + (limit - value_low) / (value_high - value_low) * (high - low)
    return LimitResult(reached=True, outcome=CROSSED, ride_limiting_speed_kmh=speed,
                       value_at_limit=_value(evaluate, speed), reason=None,
                       refinement_speed_kmh=tuple(tried_speeds),
                       refinement_value=tuple(tried_values), bracket_kmh=(low, high), **grid)
