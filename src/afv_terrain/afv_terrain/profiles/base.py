"""The road-profile interface and its errors.

A road profile is the ground elevation z(x) (m, z up) as a function of the distance x (m)
travelled along the ground, measured from the point under the first (front) road wheel at
t = 0. Wheels behind it start at negative x, so every profile is defined for all real x.
"""
from __future__ import annotations

import math
from abc import ABC, abstractmethod

import numpy as np
from numpy.typing import ArrayLike

from afv_interfaces.errors import InputError
from afv_interfaces.errors import check_positive as _check_positive


class ProfileError(InputError):
    """A profile option is missing, unknown or outside its domain, or a profile file cannot
    be read or holds a bad row (the message names the file and line).
    """


class RoadProfile(ABC):
    """Ground elevation and slope along the distance travelled.

    ``length`` (m) is where the profile's content ends (``math.inf`` for unbounded
    profiles); beyond it the ground stays as the subclass documents.
    """

    name: str = 'profile'
    length: float = math.inf

    @abstractmethod
    def elevation(self, x: ArrayLike) -> np.ndarray:
        """Elevation z(x) in m, same shape as ``x``."""

    @abstractmethod
    def slope(self, x: ArrayLike) -> np.ndarray:
        """Slope dz/dx (dimensionless), same shape as ``x``, consistent with ``elevation``."""

    @property
    def bounded(self) -> bool:
        return math.isfinite(self.length)

    def describe(self) -> dict[str, str]:
        """Key/values that identify the profile (for status messages and metadata)."""
        return {'profile': self.name, 'length_m': f'{self.length:g}'}


def distances(x: ArrayLike) -> np.ndarray:
    """``x`` as a float array (copy not guaranteed)."""
    return np.asarray(x, dtype=float)


def check_positive(value: float, field: str, source: str) -> float:
    """``value`` as a float if finite and > 0, else a ProfileError naming ``source.field``."""
    return _check_positive(value, field, error=ProfileError, source=source)


def check_finite(value: float, field: str, source: str) -> float:
    """``value`` as a float if finite, else a ProfileError naming ``source.field``."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ProfileError(f'{source}: {field}: expected a number, got {value!r}') from None
    if not math.isfinite(number):
        raise ProfileError(f'{source}: {field}: expected a finite number, got {value!r}')
    return number
