"""One terrain run: settings (the node's parameters) -> profile, wheel sampler, sample count.

Plain Python (no rclpy), so the node, the CLI and tests build runs the same way. Every error
is a ValueError subclass naming the field and the value.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from afv_dynamics.model.params import load_preset

from .profiles import RoadProfile, make_profile, road_class_by_letter
from .profiles.iso8608 import DEFAULT_LENGTH
from .wheels import WheelSampler, speed_from_kmh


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


def plan_run(settings: TerrainSettings) -> TerrainRun:
    """Build and validate a run (reads the preset and, for 'csv', the file).

    iso_class is checked whatever the profile, so a bad value is refused when it is set.
    """
    road_class_by_letter(settings.iso_class)
    profile = make_profile(settings.profile, **settings.profile_options())
    positions = load_preset(settings.model_preset).vehicle.wheel_positions
    sampler = WheelSampler(profile, positions, speed_from_kmh(settings.speed_kmh))
    count = sampler.sample_count(settings.duration_s, settings.sample_rate_hz)
    return TerrainRun(settings, profile, sampler, count)
