"""Errors of the seat-optimisation core."""
from __future__ import annotations

import math
from typing import Any

from afv_interfaces.errors import AfvRideError, InputError
from afv_interfaces.errors import check_positive as _check_positive


class SeatOptError(InputError):
    """A seat-optimisation input is outside its domain; the message names the field and value."""


class OptimisationCancelled(AfvRideError):
    """A running optimisation was asked to stop (not an input error: no ValueError)."""


def check_positive(value: Any, field: str) -> float:
    """``value`` as a float, or :class:`SeatOptError` naming ``field`` if not finite and > 0."""
    return _check_positive(value, field, error=SeatOptError)


def check_nonnegative(value: Any, field: str) -> float:
    if isinstance(value, bool):
        raise SeatOptError(f'{field}: expected a number >= 0, got {value!r}')
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise SeatOptError(f'{field}: expected a number >= 0, got {value!r}') from None
    if not math.isfinite(number) or number < 0.0:
        raise SeatOptError(f'{field}: expected a finite number >= 0, got {value!r}')
    return number

