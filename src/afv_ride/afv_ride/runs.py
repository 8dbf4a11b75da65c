"""What a ride run is: model + road + speed, and the figures reported for it (no rclpy).

Shared by ``afv-ride simulate`` (offline batch run of the model core) and
``afv-ride ride`` (the live ROS graph), so both report the same figures.
"""
from __future__ import annotations

import argparse
import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from afv_dynamics.comfort import comfort_figures
from afv_dynamics.comfort.weighting import minimum_sample_rate
from afv_dynamics.model import ModelParams, VehicleOccupantModel, build_model, load_preset
from afv_dynamics.model.stepper import SimulationResult, simulate
from afv_terrain.profiles import PROFILE_NAMES, PROFILE_OPTIONS, RoadProfile
from afv_terrain.run import LIMITS, SettingError, TerrainRun, TerrainSettings, plan_run
from afv_terrain.wheels import WheelInputs, sample_wheel_inputs, speed_from_kmh, wheel_lags

REPORTED = (('seat', 'seat.acceleration'), ('head', 'head.acceleration'))
#: Batch runs hold every sample in memory (inputs, 28 states, 47 outputs: ~0.8 kB each).
MAX_BATCH_SAMPLES = 20_000_000
INPUT_MODES = ('full', 'paper')
#: The comfort figures weight the seat and head with Wk, which needs this sample rate (Hz).
MINIMUM_RATE_HZ = minimum_sample_rate('Wk')
#: Sample rates of a reported run: the terrain's range from the Wk minimum up.
RUN_RATE = dataclasses.replace(LIMITS['sample_rate_hz'], low=MINIMUM_RATE_HZ)
#: RunSpec.profile_options key -> terrain setting (the terrain node's parameter name).
TERRAIN_FIELDS = {'amplitude': 'amplitude', 'wavelength': 'wavelength',
                  'road_class': 'iso_class', 'seed': 'seed', 'path': 'csv_path'}
#: The CLI option of each RunSpec field, option and terrain setting: errors name what the
#: user typed (``--speed-kmh``, not ``speed_kmh``).
OPTION_NAMES = {
    'preset': '--preset', 'model_preset': '--preset', 'profile': '--profile',
    'speed_kmh': '--speed-kmh', 'duration_s': '--duration', 'sample_rate_hz': '--rate',
    'amplitude': '--amplitude', 'wavelength': '--wavelength', 'road_class': '--road-class',
    'iso_class': '--road-class', 'seed': '--seed', 'path': '--csv', 'csv_path': '--csv',
    'input_mode': '--input-mode', 'seat_x': '--seat-x', 'seat_stiffness': '--seat-stiffness',
    'seat_damping': '--seat-damping',
}


class RunSpecError(SettingError):
    """A run that cannot be ridden (option not taken by the profile, too short, ...)."""


@dataclass(frozen=True)
class RunSpec:
    """Everything that defines a ride run."""

    preset: str = 'plausible'
    profile: str = 'paper-track'
    profile_options: dict[str, Any] = field(default_factory=dict)
    speed_kmh: float = 40.0
    duration_s: float = 6.0
    sample_rate_hz: float = 1000.0
    input_mode: str = 'full'
    seat_x: float | None = None
    seat_stiffness: float | None = None
    seat_damping: float | None = None

    def params(self, labels: Mapping[str, str] | None = None) -> ModelParams:
        return load_preset(self.preset).with_seat(
            stiffness=self.seat_stiffness, damping=self.seat_damping, x=self.seat_x,
            labels=labels)

    def model(self) -> VehicleOccupantModel:
        return build_model(self.params(), input_mode=self.input_mode)

    def terrain_settings(self) -> TerrainSettings:
        """The terrain node's settings for this run (its parameters, see TERRAIN_FIELDS)."""
        unknown = sorted(set(self.profile_options) - set(TERRAIN_FIELDS))
        if unknown:
            raise RunSpecError(f'profile_options: unknown option(s) {", ".join(unknown)}; '
                               f'expected {", ".join(TERRAIN_FIELDS)}')
        options = {TERRAIN_FIELDS[key]: value for key, value in self.profile_options.items()}
        return TerrainSettings(profile=self.profile, speed_kmh=self.speed_kmh,
                               duration_s=self.duration_s, sample_rate_hz=self.sample_rate_hz,
                               model_preset=self.preset, **options)

    def road(self) -> RoadProfile:
        """The road, built as the terrain node builds it (so simulate and ride agree)."""
        return plan_run(self.terrain_settings()).profile

    def validate(self, labels: Mapping[str, str] | None = None,
                 batch: bool = False) -> TerrainRun:
        """Check the whole run before any node, bag or batch exists; the terrain's plan.

        The terrain's ranges (afv_terrain.run.LIMITS, the node's parameter descriptors), the
        profile's options and file, the preset and the seat overrides (the dynamics node's
        checks), then what a reported run needs: the Wk weighting's sample rate, a bounded
        run of at least 2 samples and, for ``batch`` (simulate), one that fits in memory.
        Errors name ``labels[field]`` when given (the CLI's OPTION_NAMES).
        """
        def label(name: str) -> str:
            return (labels or {}).get(name, name)

        settings = self.terrain_settings()
        takes = PROFILE_OPTIONS.get(self.profile)
        if takes is not None:
            for key in self.profile_options:
                if key not in takes:
                    users = [name for name, options in PROFILE_OPTIONS.items() if key in options]
                    which = 'profile' if len(users) == 1 else 'profiles'
                    raise RunSpecError(f'{label(key)}: applies to {which} {", ".join(users)}, '
                                       f'not {self.profile}')
        if self.profile == 'csv' and not str(self.profile_options.get('path') or ''):
            raise RunSpecError(f'{label("path")}: the csv profile needs a profile file '
                               '(two columns: distance m, elevation m)')
        if self.input_mode not in INPUT_MODES:
            raise RunSpecError(f'{label("input_mode")}: expected one of '
                               f'{", ".join(INPUT_MODES)}, got {self.input_mode!r}')
        rate = RUN_RATE.check(self.sample_rate_hz, label('sample_rate_hz'),
                              f' (the ISO 2631-1 Wk weighting of the comfort figures needs '
                              f'>= {MINIMUM_RATE_HZ:g} Hz)')
        plan = plan_run(settings, labels)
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
        self.params(labels)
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
        params = self.params()
        return {
            'preset': self.preset, 'profile': self.profile,
            'profile_options': dict(self.profile_options), 'speed_kmh': self.speed_kmh,
            'duration_s': self.duration_s, 'sample_rate_hz': self.sample_rate_hz,
            'input_mode': self.input_mode,
            'seat_stiffness': params.vehicle.seat.stiffness,
            'seat_damping': params.vehicle.seat.damping, 'seat_x': params.vehicle.seat_x,
            'wheel_lags_s': wheel_lags(params.vehicle.wheel_positions,
                                       speed_from_kmh(self.speed_kmh)).tolist(),
        }


def add_run_options(parser: argparse.ArgumentParser) -> None:
    """Options that define a run (shared by simulate and ride)."""
    parser.add_argument('--profile', default='paper-track', choices=PROFILE_NAMES,
                        help="road profile (default: the paper's sinusoidal test track, two "
                             "cycles of A'/2 (1 - cos), A' = 0.15 m, pitch 4 m)")
    parser.add_argument('--speed-kmh', type=float, default=40.0,
                        help=f'vehicle speed: {LIMITS["speed_kmh"].describe()}')
    parser.add_argument('--duration', type=float, default=6.0,
                        help='run length (s); 0 = the whole pass of a bounded road')
    parser.add_argument('--rate', type=float, default=1000.0,
                        help=f'sample rate: {RUN_RATE.describe()}')
    parser.add_argument('--amplitude', type=float, help='profile amplitude (m)')
    parser.add_argument('--wavelength', type=float, help='profile wavelength / pitch (m)')
    parser.add_argument('--road-class', help='ISO 8608 class A-H (profile iso8608)')
    parser.add_argument('--seed', type=int, help='random-road seed (profile iso8608)')
    parser.add_argument('--csv', help='profile file (profile csv): two columns, distance (m) and '
                                      'elevation (m), separated by commas, semicolons, tabs or '
                                      'spaces; optional header line')
    parser.add_argument('--input-mode', default='full', choices=('full', 'paper'),
                        help="'full': road displacement and velocity drive the track pads "
                             "(eqs 8-14); 'paper': the printed B of eq 16 (ERRATA 2)")
    parser.add_argument('--seat-x', type=float, help='seat position Xp ahead of the c.g. (m), '
                                                     'between the rear and front road wheels')
    parser.add_argument('--seat-stiffness', type=float, help='seat suspension Kp (N/m)')
    parser.add_argument('--seat-damping', type=float, help='seat suspension Cp (N s/m)')


def spec_from_args(args: argparse.Namespace, batch: bool = False) -> RunSpec:
    """The run the options describe, validated (:meth:`RunSpec.validate`, errors naming the
    options); ``batch`` for simulate, which holds the whole run in memory.
    """
    options: dict[str, Any] = {}
    for arg, key in (('amplitude', 'amplitude'), ('wavelength', 'wavelength'),
                     ('road_class', 'road_class'), ('seed', 'seed'), ('csv', 'path')):
        value = getattr(args, arg, None)
        if value is not None:
            options[key] = value
    spec = RunSpec(preset=args.preset, profile=args.profile, profile_options=options,
                   speed_kmh=args.speed_kmh, duration_s=args.duration,
                   sample_rate_hz=args.rate, input_mode=args.input_mode, seat_x=args.seat_x,
                   seat_stiffness=args.seat_stiffness, seat_damping=args.seat_damping)
    spec.validate(OPTION_NAMES, batch=batch)
    return spec


def check_output_file(path: str | None, option: str) -> None:
    """Refuse, before a run, an output file whose directory does not exist (the run would
    otherwise end in an error after all its work).
    """
    if path is None:
        return
    folder = Path(path).parent
    if not folder.is_dir():
        raise RunSpecError(f'{option}: directory {folder} does not exist (for {path})')


def run_offline(spec: RunSpec) -> tuple[WheelInputs, SimulationResult]:
    """Batch simulation of the model core on the run's road."""
    params = spec.params()
    inputs = spec.wheel_inputs(params)
    model = build_model(params, input_mode=spec.input_mode)
    return inputs, simulate(model, inputs.time, inputs.displacement, inputs.velocity)


def signal_figures(accel: np.ndarray, sample_rate_hz: float) -> dict[str, Any]:
    """Peak and r.m.s. of vertical acceleration, plus the ISO 2631-1 (Wk) figures."""
    accel = np.asarray(accel, dtype=float)
    figures: dict[str, Any] = {
        'peak_m_s2': float(np.max(np.abs(accel))),
        'rms_m_s2': float(np.sqrt(np.mean(accel ** 2))),
    }
    iso = comfort_figures(accel, sample_rate_hz, weighting='Wk')
    figures['iso2631'] = {'weighting': 'Wk', **iso.to_dict()}
    return figures


def run_figures(time: np.ndarray, outputs: dict[str, np.ndarray],
                sample_rate_hz: float) -> dict[str, Any]:
    """``{'seat': {...}, 'head': {...}}`` from the named acceleration series."""
    return {label: signal_figures(outputs[name], sample_rate_hz) for label, name in REPORTED}


FIGURE_HEADER = ['where', 'peak m/s²', 'rms m/s²', 'Wk rms m/s²', 'VDV m/s^1.75', 'MTVV m/s²']


def figure_rows(figures: dict[str, Any]) -> list[list[str]]:
    """Text-table rows of :func:`run_figures` (same columns for simulate and ride)."""
    return [[where, f"{f['peak_m_s2']:.4f}", f"{f['rms_m_s2']:.4f}",
             f"{f['iso2631']['weighted_rms']:.4f}", f"{f['iso2631']['vdv']:.4f}",
             f"{f['iso2631']['mtvv']:.4f}"] for where, f in figures.items()]


def plot_run(path: str, time: np.ndarray, outputs: dict[str, np.ndarray], title: str) -> None:
    """PNG of seat and head vertical acceleration vs time."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(REPORTED), 1, sharex=True, figsize=(9, 5.5))
    for ax, (label, name) in zip(axes, REPORTED, strict=True):
        ax.plot(time, outputs[name], lw=0.8)
        ax.set_ylabel(f'{label} accel. (m/s²)')
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel('time (s)')
    axes[0].set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
