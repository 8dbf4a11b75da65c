"""Sample a road profile under the road wheels of a vehicle moving at constant speed.

Wheel positions are signed distances ahead of the chassis c.g. (x forward, REP 103), wheel 1
the front one, as in ``load_preset(...).vehicle.wheel_positions``. At time t the ground point
of wheel i is at x_i(t) = V t - (x_1 - x_i): every wheel runs over the same ground, wheel i
lag_i = (x_1 - x_i) / V after wheel 1 (ERRATA 3, 4). The road displacement is a_i = z(x_i)
and the road vertical velocity da_i/dt = V dz/dx(x_i), from the profile's own slope.
"""
from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from afv_interfaces.errors import InputError, check_positive

from .profiles.base import RoadProfile

KMH_TO_MS = 1.0 / 3.6


class SamplingError(InputError):
    """Bad speed, sample rate, duration or wheel positions."""


@dataclass(frozen=True)
class WheelInputs:
    """Road input under each wheel at the sample times."""

    time: np.ndarray            # (N,) s since the start of the run
    displacement: np.ndarray    # (N, W) m, a_i
    velocity: np.ndarray        # (N, W) m/s, da_i/dt

    def __len__(self) -> int:
        return self.time.size


def _positive(value: float, field: str) -> float:
    return check_positive(value, field, error=SamplingError)


def speed_from_kmh(speed_kmh: float) -> float:
    """km/h to m/s (40 km/h = 11.11 m/s)."""
    return float(speed_kmh) * KMH_TO_MS


def wheel_lags(wheel_positions: Sequence[float], speed: float) -> np.ndarray:
    """lag_i = (x_1 - x_i) / V in s for each wheel (0 for wheel 1)."""
    positions = _check_positions(wheel_positions)
    return (positions[0] - positions) / _positive(speed, 'speed')


def _check_positions(wheel_positions: Sequence[float]) -> np.ndarray:
    positions = np.asarray(wheel_positions, dtype=float)
    if positions.ndim != 1 or positions.size < 1 or not np.all(np.isfinite(positions)):
        raise SamplingError(f'wheel_positions: expected a 1-D list of finite distances (m), '
                            f'got {wheel_positions!r}')
    if np.any(positions > positions[0]):
        raise SamplingError(f'wheel_positions: wheel 1 must be the front wheel (largest x), '
                            f'got {positions.tolist()!r}')
    return positions


class WheelSampler:
    """A profile under a set of wheels at constant ``speed`` (m/s)."""

    def __init__(self, profile: RoadProfile, wheel_positions: Sequence[float],
                 speed: float) -> None:
        self.profile = profile
        self.wheel_positions = _check_positions(wheel_positions)
        self.speed = _positive(speed, 'speed')
        self.offsets = self.wheel_positions[0] - self.wheel_positions   # x_1 - x_i (m)
        self.lags = self.offsets / self.speed                           # s

    @property
    def wheel_count(self) -> int:
        return self.wheel_positions.size

    @property
    def pass_duration(self) -> float:
        """Time (s) until the last wheel leaves the profile's end; inf if unbounded."""
        return (self.profile.length + self.offsets[-1]) / self.speed

    def ground_positions(self, time: ArrayLike) -> np.ndarray:
        """x_i(t) = V t - (x_1 - x_i), shape (N, W)."""
        return self.speed * np.asarray(time, dtype=float)[:, None] - self.offsets[None, :]

    def sample(self, time: ArrayLike) -> WheelInputs:
        """Displacement and vertical velocity under every wheel at the times ``time`` (s)."""
        time = np.asarray(time, dtype=float).reshape(-1)
        ground = self.ground_positions(time)
        return WheelInputs(time, self.profile.elevation(ground),
                           self.speed * self.profile.slope(ground))

    def sample_indices(self, first: int, count: int, sample_rate: float) -> WheelInputs:
        """Samples ``first`` .. ``first + count - 1`` at t = k / sample_rate."""
        rate = _positive(sample_rate, 'sample_rate')
        return self.sample(np.arange(first, first + count) / rate)

    def sample_count(self, duration: float, sample_rate: float) -> int | None:
        """Samples in a run: round(duration * rate); for duration 0, the whole pass of a
        bounded profile (last wheel past its end, inclusive), or None (endless) if unbounded.
        """
        rate = _positive(sample_rate, 'sample_rate')
        duration = float(duration)
        if not math.isfinite(duration) or duration < 0.0:
            raise SamplingError(f'duration: expected a finite number >= 0 s, got {duration!r}')
        if duration > 0.0:
            return max(1, round(duration * rate))
        if not self.profile.bounded:
            return None
        return math.floor(max(self.pass_duration, 0.0) * rate + 1e-9) + 1


def sample_wheel_inputs(profile: RoadProfile, wheel_positions: Sequence[float], speed: float,
                        duration: float, sample_rate: float) -> WheelInputs:
    """Batch: t (N,), displacement (N, W), velocity (N, W) for a run of ``duration`` s
    (0 = the whole pass of a bounded profile) at ``sample_rate`` Hz.
    """
    sampler = WheelSampler(profile, wheel_positions, speed)
    count = sampler.sample_count(duration, sample_rate)
    if count is None:
        raise SamplingError(f'duration: 0 means endless for the unbounded profile '
                            f'{profile.name!r}; give a duration > 0 s for a batch')
    return sampler.sample_indices(0, count, sample_rate)


def iter_wheel_inputs(sampler: WheelSampler, sample_rate: float, duration: float,
                      chunk_size: int = 100) -> Iterator[WheelInputs]:
    """The same samples as the batch, in chunks of at most ``chunk_size`` (endless if the
    run is endless).
    """
    if chunk_size < 1:
        raise SamplingError(f'chunk_size: expected an integer >= 1, got {chunk_size!r}')
    count = sampler.sample_count(duration, sample_rate)
    first = 0
    while count is None or first < count:
        size = chunk_size if count is None else min(chunk_size, count - first)
        yield sampler.sample_indices(first, size, sample_rate)
        first += size
