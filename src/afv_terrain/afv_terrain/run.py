"""One terrain run: settings (the node's parameters) -> profile, wheel sampler, sample count.

Plain Python (no rclpy), so the node, the CLI and tests build runs the same way. Every error
is a ValueError subclass naming the field and the value. ``LIMITS`` is the one table of the
numeric settings' ranges: the terrain node's parameter descriptors are built from it and
:func:`check_settings` applies it, so the node and the CLI refuse the same values.
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from afv_dynamics.model.params import load_preset

from .profiles import PROFILE_NAMES, ProfileError, RoadProfile, make_profile
from .profiles.iso8608 import DEFAULT_LENGTH, ROAD_CLASSES
from .wheels import SamplingError, WheelSampler, speed_from_kmh


class SettingError(ProfileError, SamplingError):
    """A run setting outside its range (a profile and a sampling error: both areas catch it)."""


def _number_text(value: Any) -> str:
    """``value`` as a user reads it: 1e+06, nan, 3, or the repr of what is not a number."""
    if isinstance(value, (bool, np.bool_)):
        return repr(value)
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return f'{float(value):g}'
    return repr(value)


@dataclass(frozen=True)
class Limits:
    """Accepted values of one numeric setting: ``low <= value <= high`` (``low <`` if
    ``low_open``); ``quantity`` and ``unit`` make the rule readable: '0 < speed <= 150 km/h'.
    """

    low: float
    high: float
    unit: str
    quantity: str
    low_open: bool = False
    integer: bool = False

    def describe(self) -> str:
        unit = f' {self.unit}' if self.unit else ''
        return (f'{_number_text(self.low)} {"<" if self.low_open else "<="} {self.quantity} '
                f'<= {_number_text(self.high)}{unit}')

    def check(self, value: Any, label: str, why: str = '') -> float | int:
        """``value`` (as int or float) if it is within the limits, else a SettingError
        ``'{label}: expected {rule}{why}, got {value}'``.
        """
        kind = (int, np.integer) if self.integer else (int, float, np.integer, np.floating)
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, kind):
            what = 'an integer' if self.integer else 'a number'
            raise SettingError(f'{label}: expected {what}, {self.describe()}{why}, '
                               f'got {value!r}')
        number = int(value) if self.integer else float(value)
        above_low = number > self.low if self.low_open else number >= self.low
        if not (math.isfinite(number) and above_low and number <= self.high):
            raise SettingError(f'{label}: expected {self.describe()}{why}, '
                               f'got {_number_text(value)}')
        return number


#: Ranges of the numeric settings (terrain node parameter descriptors and check_settings).
LIMITS: dict[str, Limits] = {
    'speed_kmh': Limits(0.0, 150.0, 'km/h', 'speed', low_open=True),
    'amplitude': Limits(0.0, 2.0, 'm', 'amplitude'),
    'wavelength': Limits(0.01, 1000.0, 'm', 'wavelength'),
    'seed': Limits(0, 2**31 - 1, '', 'seed', integer=True),
    'road_length': Limits(1.0, 1.0e5, 'm', 'road length'),
    'sample_rate_hz': Limits(1.0, 1.0e4, 'Hz', 'rate'),
    'duration_s': Limits(0.0, 86400.0, 's', 'duration'),
}


@dataclass(frozen=True)
class TerrainSettings:
    """What defines a run; field names are the terrain node's parameter names."""

    profile: str = 'paper-track'       # one of PROFILE_NAMES
    speed_kmh: float = 40.0            # vehicle speed V (km/h)
    amplitude: float = 0.15            # A' (m); bump height for 'bump'
    wavelength: float = 4.0            # lambda (m); bump length for 'bump'
    iso_class: str = 'C'               # ISO 8608 class A..H
    seed: int = 0                      # ISO 8608 random phases
    road_length: float = DEFAULT_LENGTH   # ISO 8608 road length (m)
    csv_path: str = ''                 # CSV profile file
    sample_rate_hz: float = 1000.0
    duration_s: float = 6.0            # 0: whole pass of a bounded profile, endless otherwise
    model_preset: str = 'plausible'    # preset name or YAML path, for the wheel positions

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        return tuple(field.name for field in dataclasses.fields(cls))

    def profile_options(self) -> dict[str, Any]:
        """The options of ``make_profile`` that this profile takes from the settings."""
        if self.profile in ('paper-track', 'sinusoid', 'bump'):
            return {'amplitude': self.amplitude, 'wavelength': self.wavelength}
        if self.profile == 'iso8608':
            return {'road_class': self.iso_class, 'seed': self.seed, 'length': self.road_length}
        if self.profile == 'csv':
            return {'path': self.csv_path}
        return {}


@dataclass(frozen=True)
class TerrainRun:
    """A validated run: the sampler and how many samples (None = endless)."""

    settings: TerrainSettings
    profile: RoadProfile
    sampler: WheelSampler
    sample_count: int | None

    @property
    def sample_rate(self) -> float:
        return self.settings.sample_rate_hz

    def start_values(self) -> dict[str, str]:
        """Key/values of the 'started' status: profile, speed, lags of each wheel."""
        values = {**self.profile.describe(),
                  'speed': f'{self.sampler.speed:.6g}',
                  'speed_kmh': f'{self.settings.speed_kmh:g}',
                  'sample_rate_hz': f'{self.sample_rate:g}',
                  'samples': 'endless' if self.sample_count is None else str(self.sample_count),
                  'model_preset': self.settings.model_preset}
        for wheel, lag in enumerate(self.sampler.lags, start=1):
            values[f'lag_wheel_{wheel}'] = f'{lag:.6g}'
        return values

    def done_values(self, published: int) -> dict[str, str]:
        """Key/values of the final status: samples, duration (s), profile, speed (m/s)."""
        return {'samples': str(published), 'duration': f'{published / self.sample_rate:.6g}',
                'profile': self.profile.name, 'speed': f'{self.sampler.speed:.6g}',
                'speed_kmh': f'{self.settings.speed_kmh:g}'}


def _labeller(labels: Mapping[str, str] | None):
    return lambda field: (labels or {}).get(field, field)


def check_settings(settings: TerrainSettings, labels: Mapping[str, str] | None = None) -> None:
    """Refuse a profile name, a range (``LIMITS``) or a road class out of its domain.

    Errors name the field, or ``labels[field]`` when given (the CLI passes its option names,
    so the user reads ``--speed-kmh``, the node's user ``speed_kmh``). iso_class is checked
    whatever the profile, so a bad value is refused when it is set.
    """
    label = _labeller(labels)
    if settings.profile not in PROFILE_NAMES:
        raise SettingError(f'{label("profile")}: expected one of {", ".join(PROFILE_NAMES)}, '
                           f'got {settings.profile!r}')
    for field, limits in LIMITS.items():
        limits.check(getattr(settings, field), label(field))
    if str(settings.iso_class).strip().upper() not in ROAD_CLASSES:
        raise SettingError(f'{label("iso_class")}: expected an ISO 8608 road class, one of '
                           f'{" ".join(ROAD_CLASSES)}, got {settings.iso_class!r}')


def plan_run(settings: TerrainSettings, labels: Mapping[str, str] | None = None) -> TerrainRun:
    """Build and validate a run (reads the preset and, for 'csv', the file).

    ``labels`` renames the fields in the errors (see :func:`check_settings`).
    """
    check_settings(settings, labels)
    profile = make_profile(settings.profile, **settings.profile_options())
    positions = load_preset(settings.model_preset).vehicle.wheel_positions
    sampler = WheelSampler(profile, positions, speed_from_kmh(settings.speed_kmh))
    count = sampler.sample_count(settings.duration_s, settings.sample_rate_hz)
    return TerrainRun(settings, profile, sampler, count)
