"""Ride-limit criteria: what is limited, to which value, and its errors."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from afv_dynamics.comfort.parameters import NRMM_RIDE_LIMIT_POWER
from afv_interfaces.errors import InputError
from afv_interfaces.specs import Field

#: Standard gravity (m/s^2), for criteria in g.
STANDARD_GRAVITY = 9.80665
INCH = 0.0254  # m


class RideLimitError(InputError):
    """A ride-limit setting (criterion, scan, terrain, run) outside its domain."""


def check_range(quantity: Field, value: Any, label: str) -> float | int:
    """``quantity.check_number`` raising :class:`RideLimitError`."""
    return quantity.check_number(value, label, error=RideLimitError)


@dataclass(frozen=True)
class CriterionKind:
    name: str
    default_limit: float
    unit: str
    quantity: str          # what the value is, for tables and plots
    terrain: str           # 'random' or 'obstacle'


#: The criteria, by the name used in ``--criterion NAME[:LIMIT]``.
CRITERIA = {
    'absorbed-power': CriterionKind('absorbed-power', NRMM_RIDE_LIMIT_POWER, 'W',
                                    'average vertical absorbed power', 'random'),
    'aw': CriterionKind('aw', 0.8, 'm/s²', 'ISO 2631-1 Wk-weighted r.m.s. a_w', 'random'),
    'peak-g': CriterionKind('peak-g', 2.5, 'g', 'low-passed peak seat acceleration',
                            'obstacle'),
}


@dataclass(frozen=True)
class Criterion:
    """A criterion and its limit: the ride-limiting speed is where the value reaches it.

    ``absorbed-power`` (W, NRMM's 6 W), ``aw`` (m/s^2, ISO 2631-1 Wk-weighted r.m.s.) on
    random terrain; ``peak-g`` (g, NRMM's 2.5 g) over a discrete obstacle.
    """

    name: str = 'absorbed-power'
    limit: float = CRITERIA['absorbed-power'].default_limit

    def __post_init__(self) -> None:
        if self.name not in CRITERIA:
            raise RideLimitError(f'criterion: expected one of {", ".join(CRITERIA)}, got '
                                 f'{self.name!r}')
        if not (isinstance(self.limit, (int, float)) and math.isfinite(self.limit)
                and self.limit > 0):
            raise RideLimitError(f'criterion {self.name}: expected a limit > 0 '
                                 f'{CRITERIA[self.name].unit}, got {self.limit!r}')

    @property
    def kind(self) -> CriterionKind:
        return CRITERIA[self.name]

    @property
    def unit(self) -> str:
        return self.kind.unit

    @property
    def terrain(self) -> str:
        return self.kind.terrain

    @property
    def text(self) -> str:
        return f'{self.name}:{self.limit:g}'

    def to_dict(self) -> dict:
        return {'name': self.name, 'limit': self.limit, 'unit': self.unit,
                'quantity': self.kind.quantity, 'text': self.text}


def parse_criterion(text: str, label: str = '--criterion') -> Criterion:
    """``NAME[:LIMIT]`` -> :class:`Criterion` (``absorbed-power:6``, ``aw:0.8``, ``peak-g``)."""
    name, sep, value = str(text).strip().partition(':')
    if name not in CRITERIA:
        raise RideLimitError(f'{label}: expected NAME[:LIMIT] with NAME one of '
                             f'{", ".join(CRITERIA)}, got {text!r}')
    if not sep:
        return Criterion(name, CRITERIA[name].default_limit)
    try:
        limit = float(value)
    except ValueError:
        raise RideLimitError(f'{label}: the limit after {name}: must be a number '
                             f'({CRITERIA[name].unit}), got {value!r}') from None
    if not (math.isfinite(limit) and limit > 0):
        raise RideLimitError(f'{label}: expected a limit > 0 {CRITERIA[name].unit}, got '
                             f'{value!r}')
    return Criterion(name, limit)
