"""What a ride run is: model + road + speed, and the figures reported for it (no rclpy).

Shared by ``afv-ride simulate`` (offline batch run of the model core) and
``afv-ride ride`` (the live ROS graph), so both report the same figures.
"""
from __future__ import annotations

import argparse
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from afv_dynamics.comfort import comfort_figures
from afv_dynamics.model import ModelParams, VehicleOccupantModel, build_model, load_preset
from afv_dynamics.model.stepper import SimulationResult, simulate
from afv_terrain.profiles import PROFILE_NAMES, RoadProfile, make_profile
from afv_terrain.wheels import WheelInputs, sample_wheel_inputs, speed_from_kmh, wheel_lags

REPORTED = (('seat', 'seat.acceleration'), ('head', 'head.acceleration'))
#: Batch runs hold every sample in memory (inputs, 28 states, 47 outputs: ~0.8 kB each).
MAX_BATCH_SAMPLES = 20_000_000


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

    def params(self) -> ModelParams:
        return load_preset(self.preset).with_seat(
            stiffness=self.seat_stiffness, damping=self.seat_damping, x=self.seat_x)

    def model(self) -> VehicleOccupantModel:
        return build_model(self.params(), input_mode=self.input_mode)

    def road(self) -> RoadProfile:
        return make_profile(self.profile, **self.profile_options)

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
    parser.add_argument('--speed-kmh', type=float, default=40.0, help='vehicle speed (km/h)')
    parser.add_argument('--duration', type=float, default=6.0, help='run length (s)')
    parser.add_argument('--rate', type=float, default=1000.0, help='sample rate (Hz)')
    parser.add_argument('--amplitude', type=float, help='profile amplitude (m)')
    parser.add_argument('--wavelength', type=float, help='profile wavelength / pitch (m)')
    parser.add_argument('--road-class', help='ISO 8608 class A-H (profile iso8608)')
    parser.add_argument('--seed', type=int, help='random-road seed (profile iso8608)')
    parser.add_argument('--csv', help='profile file: distance (m), elevation (m) (profile csv)')
    parser.add_argument('--input-mode', default='full', choices=('full', 'paper'),
                        help="'full': road displacement and velocity drive the track pads "
                             "(eqs 8-14); 'paper': the printed B of eq 16 (ERRATA 2)")
    parser.add_argument('--seat-x', type=float, help='seat position Xp ahead of the c.g. (m)')
    parser.add_argument('--seat-stiffness', type=float, help='seat suspension Kp (N/m)')
    parser.add_argument('--seat-damping', type=float, help='seat suspension Cp (N s/m)')


def spec_from_args(args: argparse.Namespace) -> RunSpec:
    if args.profile == 'csv' and not args.csv:
        raise ValueError('--csv: the csv profile needs a profile file (distance m, elevation m)')
    options: dict[str, Any] = {}
    for arg, key in (('amplitude', 'amplitude'), ('wavelength', 'wavelength'),
                     ('road_class', 'road_class'), ('seed', 'seed'), ('csv', 'path')):
        value = getattr(args, arg, None)
        if value is not None:
            options[key] = value
    return RunSpec(preset=args.preset, profile=args.profile, profile_options=options,
                   speed_kmh=args.speed_kmh, duration_s=args.duration,
                   sample_rate_hz=args.rate, input_mode=args.input_mode, seat_x=args.seat_x,
                   seat_stiffness=args.seat_stiffness, seat_damping=args.seat_damping)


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
    for ax, (label, name) in zip(axes, REPORTED):
        ax.plot(time, outputs[name], lw=0.8)
        ax.set_ylabel(f'{label} accel. (m/s²)')
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel('time (s)')
    axes[0].set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
