"""One terrain run: settings (the node's parameters) -> profile, wheel sampler, sample count.

Plain Python (no rclpy), so the node, the CLI and tests build runs the same way. Every error
is a ValueError subclass naming the field and the value. :class:`TerrainSettings` is the one
source of a run's defaults, units and ranges (:mod:`afv_interfaces.specs`): the terrain
node's parameter declarations (descriptors with ranges), the run options of ``afv-ride
simulate``/``ride`` and :class:`afv_ride.run.spec.RunSpec` are generated from it, so the node
and the CLI take and refuse the same values. ``LIMITS`` is a view of its numeric settings.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from afv_interfaces.specs import Field, Settings, SpecError, fields, setting

from .profiles import PROFILE_NAMES, RoadProfile, make_profile
from .profiles.closed_form import PAPER_AMPLITUDE, PAPER_WAVELENGTH
from .profiles.iso8608 import DEFAULT_LENGTH, ROAD_CLASSES
from .wheels import WheelSampler, speed_from_kmh

#: Section 2.2 of the paper: the test track is ridden at 40 km/h.
PAPER_SPEED_KMH = 40.0
#: Signed x (m) of the seven road wheels ahead of the c.g., front first (paper Table 3: the
#: numbers of afv_dynamics' 'paper' preset, which a test checks; the terrain knows no model).
PAPER_WHEEL_POSITIONS_M = (2.5, 1.7, 0.8, 0.0, -0.8, -1.6, -2.7)


class SettingError(SpecError):
    """A terrain run setting outside its range (a spec error of the settings framework)."""


#: The profiles each profile setting applies to, and its option name in ``make_profile``.
PROFILE_SETTINGS: dict[str, tuple[tuple[str, ...], str]] = {
    'amplitude_m': (('paper-track', 'sinusoid', 'bump'), 'amplitude'),
    'wavelength_m': (('paper-track', 'sinusoid', 'bump'), 'wavelength'),
    'road_class': (('iso8608',), 'road_class'),
    'road_seed': (('iso8608',), 'seed'),
    'road_length_m': (('iso8608',), 'length'),
    'csv_path': (('csv',), 'path'),
}


@dataclass(frozen=True)
class TerrainSettingsBase(Settings):
    """Settings of the terrain area: their errors are :class:`SettingError`."""

    def __post_init__(self) -> None:
        try:
            super().__post_init__()
        except SettingError:
            raise
        except SpecError as exc:     # the area's own error, so terrain callers see it
            raise SettingError(str(exc)) from None


@dataclass(frozen=True)
class TerrainSettings(TerrainSettingsBase):
    """What defines a run; field names are the terrain node's parameter names.

    Defaults: the paper's test track (section 2.2: A' = 0.15 m, pitch 4 m) at 40 km/h, 6 s
    at 1 kHz.
    """

    profile: str = setting(
        'paper-track', "road profile: 'paper-track' (two (1 - cos) waves of the paper), "
        "'sinusoid' (endless), 'bump' (one wave), 'iso8608' (a random road of road_class) or "
        "'csv' (a profile file, csv_path)", choices=PROFILE_NAMES)
    speed_kmh: float = setting(PAPER_SPEED_KMH, 'vehicle speed V', unit='km/h', above=0.0,
                               maximum=150.0)
    amplitude_m: float = setting(
        PAPER_AMPLITUDE, "amplitude: paper-track swings 0..A' (1 - cos), sinusoid +/-A "
        '(ERRATA 5); the height of a bump', unit='m', minimum=0.0, maximum=2.0)
    wavelength_m: float = setting(PAPER_WAVELENGTH, 'wavelength lambda (pitch); the length of '
                                  'a bump', unit='m', minimum=0.01, maximum=1000.0)
    road_class: str = setting('C', 'ISO 8608 road class of the iso8608 profile',
                              choices=ROAD_CLASSES)
    road_seed: int = setting(0, 'ISO 8608 random-phase seed (same seed, same road)',
                             minimum=0, maximum=2**31 - 1)
    road_length_m: float = setting(DEFAULT_LENGTH, 'ISO 8608 road length; periodic beyond',
                                   unit='m', minimum=1.0, maximum=1.0e5)
    csv_path: str = setting('', 'profile file of the csv profile: two columns, distance (m) '
                            'and elevation (m), separated by commas, semicolons, tabs or '
                            'spaces; optional header line')
    sample_rate_hz: float = setting(1000.0, 'samples per second of simulation time',
                                    unit='Hz', minimum=1.0, maximum=1.0e4)
    duration_s: float = setting(6.0, 'run length; 0 = the whole pass of a bounded profile, '
                                'endless otherwise', unit='s', minimum=0.0, maximum=86400.0)
    wheel_positions_m: tuple[float, ...] = setting(
        PAPER_WHEEL_POSITIONS_M, 'signed x of the road wheels ahead of the c.g., wheel 1 (the '
        'front one) first, strictly decreasing; the composed graph and the CLI set them from '
        'the vehicle preset', unit='m', min_length=1)


    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in fields(cls))

    def profile_options(self) -> dict[str, Any]:
        """The options of ``make_profile`` that this profile takes from the settings."""
        return {option: getattr(self, name)
                for name, (profiles, option) in PROFILE_SETTINGS.items()
                if self.profile in profiles}


#: The numeric settings of :class:`TerrainSettings` by name (a view of its specs, not a second
#: table): ``LIMITS['speed_kmh'].check_number(value, label)`` checks a speed given elsewhere.
LIMITS: dict[str, Field] = {f.name: f for f in fields(TerrainSettings)
                            if f.kind in (int, float) and not f.sequence}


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
                  'samples': 'endless' if self.sample_count is None else str(self.sample_count)}
        for wheel, lag in enumerate(self.sampler.lags, start=1):
            values[f'lag_wheel_{wheel}'] = f'{lag:.6g}'
        return values

    def done_values(self, published: int) -> dict[str, str]:
        """Key/values of the final status: samples, duration (s), profile, speed (m/s)."""
        return {'samples': str(published), 'duration': f'{published / self.sample_rate:.6g}',
                'profile': self.profile.name, 'speed': f'{self.sampler.speed:.6g}',
                'speed_kmh': f'{self.settings.speed_kmh:g}'}


def plan_run(settings: TerrainSettings) -> TerrainRun:
    """Build a run of checked ``settings`` (reads the file of a 'csv' profile)."""
    profile = make_profile(settings.profile, **settings.profile_options())
    sampler = WheelSampler(profile, settings.wheel_positions_m,
                           speed_from_kmh(settings.speed_kmh))
    count = sampler.sample_count(settings.duration_s, settings.sample_rate_hz)
    return TerrainRun(settings, profile, sampler, count)
