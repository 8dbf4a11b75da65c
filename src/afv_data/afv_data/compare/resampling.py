"""Bring a series to a uniform rate (anti-aliased with ``resample_poly``) and evaluate it on
any time grid (cubic spline), for comparison over a common interval.
"""
from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
from scipy import interpolate, signal

from afv_data.compare.errors import CompareError

#: Relative spread of the sample steps accepted as uniform.
UNIFORM_TOLERANCE = 1e-3
#: Rates within this relative difference are treated as equal (no resampling).
RATE_TOLERANCE = 1e-6


def mean_rate(time: np.ndarray) -> float:
    """(N - 1) / (t_last - t_first) in Hz."""
    return (time.size - 1) / float(time[-1] - time[0])


def uniform_series(time: np.ndarray, values: np.ndarray) -> tuple[float, float, np.ndarray]:
    """``(t0, rate, values)`` on a uniform grid at the series' mean rate (spline if jittered)."""
    rate = mean_rate(time)
    steps = np.diff(time)
    if np.max(np.abs(steps * rate - 1.0)) <= UNIFORM_TOLERANCE:
        return float(time[0]), rate, np.asarray(values, dtype=float)
    grid = time[0] + np.arange(time.size) / rate
    grid[-1] = min(grid[-1], time[-1])
    return float(time[0]), rate, interpolate.make_interp_spline(time, values, k=3)(grid)


def decimate_to(values: np.ndarray, rate: float, target: float) -> tuple[float, np.ndarray]:
    """Low-pass and resample ``values`` from ``rate`` down to about ``target`` Hz.

    Returns the exact new rate (a rational multiple of ``rate``) and the samples; rates
    at or below ``target`` are returned unchanged.
    """
    if rate <= target * (1.0 + RATE_TOLERANCE):
        return rate, values
    ratio = Fraction(target / rate).limit_denominator(1000)
    if ratio.numerator == 0:
        raise CompareError(f'rate {target:g} Hz is too low for a series sampled at {rate:g} Hz '
                           '(ratio below 1/1000)')
    out = signal.resample_poly(values, ratio.numerator, ratio.denominator, padtype='line')
    return rate * ratio.numerator / ratio.denominator, out


class UniformSeries:
    """A series at a uniform rate no higher than ``max_rate``, evaluable at any times."""

    def __init__(self, time: np.ndarray, values: np.ndarray, max_rate: float) -> None:
        self.start, rate, uniform = uniform_series(np.asarray(time, float),
                                                   np.asarray(values, float))
        self.rate, self.values = decimate_to(uniform, rate, max_rate)
        self.end = self.start + (self.values.size - 1) / self.rate
        grid = self.start + np.arange(self.values.size) / self.rate
        self._spline = interpolate.make_interp_spline(grid, self.values, k=3)

    def __call__(self, times: np.ndarray, shift: float = 0.0) -> np.ndarray:
        """Values at ``times + shift`` (inside [start, end]; 1 ns slack at the ends)."""
        at = np.clip(np.asarray(times, float) + shift, self.start, self.end)
        return self._spline(at)


def common_grid(start: float, end: float, rate: float, label: str = '') -> np.ndarray:
    """T = start + k / rate for k = 0.. while t <= end (at least 16 samples)."""
    count = int(math.floor((end - start) * rate + 1e-6)) + 1 if end > start else 0
    if count < 16:
        raise CompareError(f'{label}overlap {start:.6g}..{end:.6g} s holds {max(count, 0)} samples '
                           f'at {rate:g} Hz; expected >= 16 (do the time stamps overlap? '
                           'try --max-lag-s or check the sources)')
    return start + np.arange(count) / rate
