"""Conversion of accelerometer readings to m/s^2."""
from __future__ import annotations

import math

from afv_data.daq.errors import DaqError
from afv_data.daq.options import UNITS

STANDARD_GRAVITY = 9.80665   # m/s^2 per g (CGPM 1901, exact)

_ALIASES = {'m/s2': 'm/s2', 'm/s^2': 'm/s2', 'mps2': 'm/s2', 'g': 'g', 'v': 'V', 'V': 'V',
            'volt': 'V', 'volts': 'V'}


def normalise_units(units: str) -> str:
    key = units if units in _ALIASES else units.lower()
    if key not in _ALIASES:
        raise DaqError(f"units {units!r} not understood; expected one of {', '.join(UNITS)}")
    return _ALIASES[key]


def scale_to_si(units: str, sensitivity_mv_per_g: float | None = None) -> float:
    """Factor turning a reading in ``units`` into m/s^2.

    ``V`` needs the sensor sensitivity in mV/g: a = (1000 * volts / sensitivity) g.
    """
    units = normalise_units(units)
    if units == 'm/s2':
        return 1.0
    if units == 'g':
        return STANDARD_GRAVITY
    if sensitivity_mv_per_g is None:
        raise DaqError('units V need the sensor sensitivity (sensitivity_mv_per_g, mV/g)')
    if not (math.isfinite(sensitivity_mv_per_g) and sensitivity_mv_per_g > 0.0):
        raise DaqError(f'sensitivity_mv_per_g must be a positive number of mV/g, '
                       f'got {sensitivity_mv_per_g!r}')
    return 1000.0 / sensitivity_mv_per_g * STANDARD_GRAVITY
