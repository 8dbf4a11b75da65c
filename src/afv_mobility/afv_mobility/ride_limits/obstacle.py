"""Ride-limiting speed over a discrete obstacle, by time-domain runs.

A half-round of height h (:class:`~afv_terrain.profiles.HalfRound`) on flat ground, met by
each wheel in turn (wheel i (x_1 - x_i) / V after the first), from rest. The seat
acceleration is computed with the exact first-order-hold batch stepper of the model core
(:mod:`afv_dynamics.model.batch`), low-pass filtered (:class:`PeakFilter`, by default a
4th-order Butterworth at 30 Hz as NRMM's shock criterion uses), and its peak |a| compared
with the limit (2.5 g).

The half-round's slope is unbounded at its edges, so the road *velocity* input of the
track pads cannot be sampled; the runs use the model with that input eliminated by a change
of state (:meth:`~afv_mobility.ride_limits.vehicle.DisplacementSystem.eliminate_velocity`),
exact for any continuous road, and the first-order hold on the displacement alone. The
sample rate follows the obstacle: at least ``samples_per_obstacle`` samples while a wheel
is on it (2 h / V) and at least ``min_rate_hz``.

Filter. Zero-phase (forward-backward, ``scipy.signal.sosfiltfilt``) by default: the peak of
a shock is read off a record after the run, and a causal filter would add its own delay and
step-response overshoot (a 4th-order Butterworth overshoots a step by ~11 %) to the peak it
is meant to measure; forward-backward filtering has no phase shift, at the price of a
squared magnitude response (-6 dB at the cut-off instead of -3 dB, 8th-order roll-off).
``zero_phase=False`` gives the causal filter an on-line instrument would apply.
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from scipy import signal

from afv_dynamics.model.batch import simulate_outputs_fast
from afv_dynamics.model.discretisation import discretise_foh
from afv_interfaces.specs import quantity
from afv_terrain.profiles.obstacles import HalfRound
from afv_terrain.wheels import speed_from_kmh

from .criteria import INCH, STANDARD_GRAVITY, Criterion, RideLimitError, check_range
from .scan import LimitResult, SpeedScan, find_limit
from .vehicle import DisplacementSystem, VehicleSpec

#: Obstacle heights accepted (m).
HEIGHT = quantity('height_m', 'obstacle height', unit='m', above=0.0, maximum=2.0)
#: A run holds every sample in memory; beyond this it is refused.
MAX_SAMPLES = 5_000_000


@dataclass(frozen=True)
class PeakFilter:
    """Butterworth low-pass applied before the peak is taken; ``cutoff_hz`` 0 = none."""

    cutoff_hz: float = 30.0
    order: int = 4
    zero_phase: bool = True

    def validate(self, labels: Mapping[str, str] | None = None) -> PeakFilter:
        def label(name: str) -> str:
            return (labels or {}).get(name, name)

        if not (isinstance(self.cutoff_hz, (int, float)) and math.isfinite(self.cutoff_hz)
                and self.cutoff_hz >= 0):
            raise RideLimitError(f'{label("cutoff_hz")}: expected a cut-off >= 0 Hz (0: no '
                                 f'filter), got {self.cutoff_hz!r}')
        if isinstance(self.order, bool) or not isinstance(self.order, int) or not (
                1 <= self.order <= 12):
            raise RideLimitError(f'{label("order")}: expected an integer order 1..12, got '
                                 f'{self.order!r}')
        return self

    def apply(self, accel: np.ndarray, rate_hz: float) -> np.ndarray:
        if not self.cutoff_hz:
            return accel
        if self.cutoff_hz >= 0.5 * rate_hz:
            raise RideLimitError(f'low-pass cut-off {self.cutoff_hz:g} Hz is not below the '
                                 f'Nyquist frequency of {rate_hz:g} Hz')
        sos = signal.butter(self.order, self.cutoff_hz, btype='low', fs=rate_hz, output='sos')
        return signal.sosfiltfilt(sos, accel) if self.zero_phase else signal.sosfilt(sos, accel)

    def describe(self) -> dict:
        if not self.cutoff_hz:
            return {'kind': 'none'}
        return {'kind': 'butterworth', 'cutoff_hz': self.cutoff_hz, 'order': self.order,
                'phase': 'zero-phase (forward-backward)' if self.zero_phase else 'causal'}


@dataclass(frozen=True)
class ObstacleRun:
    """How an obstacle run is sampled and how long it lasts after the last wheel."""

    settle_s: float = 1.5
    min_rate_hz: float = 2000.0
    samples_per_obstacle: int = 200

    def rate_hz(self, height_m: float, speed_m_s: float) -> float:
        return max(self.min_rate_hz, self.samples_per_obstacle * speed_m_s / (2.0 * height_m))


@dataclass(frozen=True)
class ObstacleRecord:
    """Seat acceleration (m/s^2, unfiltered and filtered) of one obstacle run."""

    time_s: np.ndarray
    acceleration: np.ndarray
    filtered: np.ndarray
    rate_hz: float

    @property
    def peak_m_s2(self) -> float:
        return float(np.max(np.abs(self.filtered)))

    @property
    def peak_time_s(self) -> float:
        return float(self.time_s[int(np.argmax(np.abs(self.filtered)))])


def obstacle_record(system: DisplacementSystem, height_m: float, speed_m_s: float,
                    peak_filter: PeakFilter = PeakFilter(), run: ObstacleRun = ObstacleRun(),
                    rate_hz: float | None = None) -> ObstacleRecord:
    """Run ``system`` from rest over a half-round of ``height_m`` at ``speed_m_s``.

    The front wheel reaches the obstacle's leading edge at t = 0; the run ends ``settle_s``
    after the last wheel has left it. ``rate_hz`` overrides the run's sample rate.
    """
    height = check_range(HEIGHT, height_m, 'obstacle height')
    if not (math.isfinite(speed_m_s) and speed_m_s > 0):
        raise RideLimitError(f'speed: expected > 0 m/s, got {speed_m_s!r}')
    rate = float(rate_hz) if rate_hz is not None else run.rate_hz(height, speed_m_s)
    duration = (float(np.max(system.offsets_m)) + 2.0 * height) / speed_m_s + run.settle_s
    samples = math.ceil(duration * rate) + 1
    if samples > MAX_SAMPLES:
        raise RideLimitError(f'obstacle run of {duration:.3g} s at {rate:.3g} Hz needs '
                             f'{samples:.3g} samples, over the {MAX_SAMPLES:.0e} a run holds; '
                             'take a higher obstacle or a lower speed')
    time = np.arange(samples) / rate
    profile = HalfRound(height)
    ground = speed_m_s * time[:, None] - system.offsets_m[None, :]
    road = profile.elevation(ground)
    disc = discretise_foh(system.a, system.b, 1.0 / rate)
    accel = simulate_outputs_fast(disc, road, np.zeros(system.a.shape[0]),
                                  system.c[None, :], system.d[None, :])[:, 0]
    return ObstacleRecord(time, accel, peak_filter.apply(accel, rate), rate)


@dataclass(frozen=True)
class ObstacleCase:
    """One ride-limit case over a half-round (a pure function of this: :func:`ride_limit`)."""

    vehicle: VehicleSpec = VehicleSpec()
    height_m: float = 0.2
    criterion: Criterion = Criterion('peak-g', 2.5)
    scan: SpeedScan = SpeedScan()
    peak_filter: PeakFilter = PeakFilter()
    run: ObstacleRun = ObstacleRun()

    method = 'time-domain'

    def validate(self, labels: Mapping[str, str] | None = None) -> ObstacleCase:
        def label(name: str) -> str:
            return (labels or {}).get(name, name)

        if self.criterion.terrain != 'obstacle':
            raise RideLimitError(f'{label("criterion")}: {self.criterion.name} applies to '
                                 'random terrain (--road-class, --rms-elevation-m); over an '
                                 'obstacle use peak-g[:g]')
        check_range(HEIGHT, self.height_m, label('height_m'))
        self.scan.validate(labels)
        self.peak_filter.validate(labels)
        validate = getattr(self.vehicle, 'validate', None)
        if validate is not None:
            validate(labels)
        return self

    def describe(self) -> dict:
        return {'method': self.method, 'terrain': 'obstacle', 'shape': 'half-round',
                'height_m': self.height_m, 'height_in': self.height_m / INCH,
                'filter': self.peak_filter.describe(), 'settle_s': self.run.settle_s,
                'min_rate_hz': self.run.min_rate_hz,
                'samples_per_obstacle': self.run.samples_per_obstacle,
                'vehicle': self.vehicle.describe(), 'scan_settings': self.scan.to_dict()}


def obstacle_limit(case: ObstacleCase) -> LimitResult:
    """The ride-limiting speed of ``case`` (scan + bisection of time-domain runs)."""
    system = case.vehicle.displacement_system()
    peaks: dict[float, ObstacleRecord] = {}

    def evaluate(speed_kmh: float) -> float:
        record = obstacle_record(system, case.height_m, speed_from_kmh(speed_kmh),
                                 case.peak_filter, case.run)
        peaks[speed_kmh] = record
        return record.peak_m_s2 / STANDARD_GRAVITY

    result = find_limit(evaluate, case.criterion, case.scan)
    grid = [peaks[v] for v in result.speed_kmh]
    result.details.update(
        # peak_m_s2 unfiltered, as in every figures block; the criterion's is low-passed
        lowpass_peak_m_s2=[r.peak_m_s2 for r in grid],
        peak_m_s2=[float(np.max(np.abs(r.acceleration))) for r in grid],
        peak_time_s=[r.peak_time_s for r in grid], rate_hz=[r.rate_hz for r in grid])
    return result
