"""What a ride run is: model + road + speed, checked whole before it is ridden (no rclpy).

:class:`RunSpec` composes the terrain node's settings and the dynamics node's; shared by
``afv-ride simulate`` (offline batch run) and ``afv-ride ride`` (the live ROS graph).
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from afv_dynamics.comfort.parameters import minimum_sample_rate
from afv_dynamics.model.params import ModelParams
from afv_dynamics.model.statespace import VehicleOccupantModel, build_model
from afv_dynamics.settings import ModelSettings
from afv_interfaces.specs import SpecError, fields, narrowed
from afv_terrain.profiles import RoadProfile
from afv_terrain.run import (
    LIMITS,
    PROFILE_SETTINGS,
    SettingError,
    TerrainRun,
    TerrainSettings,
    plan_run,
)
from afv_terrain.wheels import WheelInputs, sample_wheel_inputs, speed_from_kmh, wheel_lags

#: Batch runs hold every sample in memory (inputs, 28 states, 47 outputs: ~0.8 kB each).
MAX_BATCH_SAMPLES = 20_000_000
#: The comfort figures weight the seat and head with Wk, which needs this sample rate (Hz).
MINIMUM_RATE_HZ = minimum_sample_rate('Wk')
#: Sample rates of a reported run: the terrain's range from the Wk minimum up.
RUN_RATE = narrowed(LIMITS['sample_rate_hz'], minimum=MINIMUM_RATE_HZ)
#: The settings classes a run is made of, in the order of the CLI's options.
RUN_SETTINGS = (TerrainSettings, ModelSettings)


class RunSpecError(SpecError):
    """A run that cannot be ridden (option not taken by the profile, too short, ...)."""


@dataclass(frozen=True)
class RunSpec:
    """Everything that defines a ride run: the terrain node's settings and the model's.

    No field of its own: the defaults, units and ranges are those of
    :class:`~afv_terrain.run.TerrainSettings` and
    :class:`~afv_dynamics.settings.ModelSettings`; ``given`` names the terrain settings the
    user set, so that one the profile does not take is refused (:meth:`validate`).
    """

    terrain: TerrainSettings = TerrainSettings()
    model: ModelSettings = ModelSettings()
    given: frozenset[str] = frozenset()

    @classmethod
    def of(cls, **values: Any) -> RunSpec:
        """A run from setting names of either class (``RunSpec.of(speed_kmh=30.0,
        preset='paper')``); the names given are the ``given`` ones.
        """
        parts = []
        for settings_class in RUN_SETTINGS:
            names = {f.name for f in fields(settings_class)}
            parts.append(settings_class(**{k: v for k, v in values.items() if k in names}))
        known = {f.name for c in RUN_SETTINGS for f in fields(c)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise RunSpecError(f'unknown run setting(s) {", ".join(unknown)}; expected '
                               f'{", ".join(sorted(known))}')
        return cls(*parts, given=frozenset(values) & {f.name for f in fields(TerrainSettings)})

    # The run's headline settings, read where they are defined.
    @property
    def preset(self) -> str:
        return self.model.preset

    @property
    def input_mode(self) -> str:
        return self.model.input_mode

    @property
    def profile(self) -> str:
        return self.terrain.profile

    @property
    def speed_kmh(self) -> float:
        return self.terrain.speed_kmh

    @property
    def duration_s(self) -> float:
        return self.terrain.duration_s

    @property
    def sample_rate_hz(self) -> float:
        return self.terrain.sample_rate_hz

    def params(self, labels: Mapping[str, str] | None = None) -> ModelParams:
        return self.model.params(labels)

    def build_model(self) -> VehicleOccupantModel:
        return build_model(self.params(), input_mode=self.input_mode)

    def terrain_settings(self) -> TerrainSettings:
        """The terrain node's settings for this run: ``terrain``, with the wheel positions of
        the model's preset.
        """
        positions = tuple(float(x) for x in self.params().vehicle.wheel_positions)
        return self.terrain.replace(wheel_positions_m=positions)

    def profile_options(self) -> dict[str, Any]:
        """The terrain settings the run's profile takes, by setting name."""
        return {name: getattr(self.terrain, name)
                for name, (profiles, _) in PROFILE_SETTINGS.items() if self.profile in profiles}

    def road(self) -> RoadProfile:
        """The road, built as the terrain node builds it (so simulate and ride agree)."""
        return plan_run(self.terrain_settings()).profile

    def validate(self, labels: Mapping[str, str] | None = None,
                 batch: bool = False) -> TerrainRun:
        """Check the whole run before any node, bag or batch exists; the terrain's plan.

        The settings' own ranges are checked when they are made; here: the settings the
        profile takes and its file, the preset and the seat overrides (the dynamics node's
        checks), then what a reported run needs: the Wk weighting's sample rate, a bounded
        run of at least 2 samples and, for ``batch`` (simulate), one that fits in memory.
        Errors name ``labels[field]`` when given (the CLI's
        :data:`~afv_ride.cli.run_options.OPTION_NAMES`).
        """
        def label(name: str) -> str:
            return (labels or {}).get(name, name)

        for name in sorted(self.given):
            profiles = PROFILE_SETTINGS.get(name, (None,))[0]
            if profiles is not None and self.profile not in profiles:
                which = 'profile' if len(profiles) == 1 else 'profiles'
                raise RunSpecError(f'{label(name)}: applies to {which} {", ".join(profiles)}, '
                                   f'not {self.profile}')
        if self.profile == 'csv' and not self.terrain.csv_path:
            raise RunSpecError(f'{label("csv_path")}: the csv profile needs a profile file '
                               '(two columns: distance m, elevation m)')
        rate = RUN_RATE.check_number(self.sample_rate_hz, label('sample_rate_hz'),
                                     f' (the ISO 2631-1 Wk weighting of the comfort figures '
                                     f'needs >= {MINIMUM_RATE_HZ:g} Hz)', error=SettingError)
        self.params(labels)
        plan = plan_run(self.terrain_settings())
        duration = float(self.duration_s)
        if plan.sample_count is None:
            raise RunSpecError(f'{label("duration_s")}: 0 means the whole pass of a bounded '
                               f'road, and {self.profile} is endless; give a duration > 0 s')
        if 0.0 < duration * rate < 2.0 - 1e-9:
            raise RunSpecError(f'{label("duration_s")}: expected at least 2 sample periods '
                               f'(>= {2.0 / rate:g} s at {rate:g} Hz) or 0 for the whole '
                               f'pass, got {duration:g}')
        if batch and plan.sample_count > MAX_BATCH_SAMPLES:
            raise RunSpecError(f'{label("duration_s")}: {plan.sample_count:.3g} samples '
                               f'({duration:g} s at {rate:g} Hz) are over the '
                               f'{MAX_BATCH_SAMPLES:.0e} a batch run holds in memory; shorten '
                               'the run or lower the rate')
        return plan

    def wheel_inputs(self, params: ModelParams | None = None) -> WheelInputs:
        samples = self.duration_s * self.sample_rate_hz
        if samples > MAX_BATCH_SAMPLES:
            raise ValueError(f'duration: {self.duration_s:g} s at {self.sample_rate_hz:g} Hz is '
                             f'{samples:.3g} samples, over the {MAX_BATCH_SAMPLES:.0e} a batch '
                             'run holds in memory; shorten the run or lower the rate')
        params = params or self.params()
        return sample_wheel_inputs(self.road(), params.vehicle.wheel_positions,
                                   speed_from_kmh(self.speed_kmh), self.duration_s,
                                   self.sample_rate_hz)

    def describe(self) -> dict[str, Any]:
        """The run as JSON-ready data: its headline, the settings in force and wheel lags."""
        params = self.params()
        return {
            'preset': self.preset, 'profile': self.profile,
            'profile_options': self.profile_options(), 'speed_kmh': self.speed_kmh,
            'duration_s': self.duration_s, 'sample_rate_hz': self.sample_rate_hz,
            'input_mode': self.input_mode,
            'seat_stiffness_n_per_m': params.vehicle.seat.stiffness,
            'seat_damping_n_s_per_m': params.vehicle.seat.damping,
            'seat_x_m': params.vehicle.seat_x,
            'wheel_lags_s': wheel_lags(params.vehicle.wheel_positions,
                                       speed_from_kmh(self.speed_kmh)).tolist(),
        }
