"""ISO 2631-1 clause 6 evaluation quantities of a (weighted) acceleration signal.

Every function takes the signal as a 1-D array of samples at ``fs`` Hz; the integrals of
the standard are the rectangle sums over the samples (T = N / fs).
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike
from scipy import signal

from afv_interfaces import errors

from .errors import ComfortError

DEFAULT_TAU = 1.0  # s, the 'slow' integration time recommended by ISO 2631-1 §6.3.1
MTVV_RATIO_LIMIT = 1.5  # ISO 2631-1 Eq. (7)
VDV_RATIO_LIMIT = 1.75  # ISO 2631-1 Eq. (8)
RUNNING_RMS_METHODS = ('exponential', 'linear')


def as_signal(accel: ArrayLike, name: str = 'accel') -> np.ndarray:
    """Return ``accel`` as a non-empty, finite, 1-D float array, else raise ComfortError."""
    x = np.asarray(accel, dtype=float)
    if x.ndim != 1 or x.size == 0:
        raise ComfortError(f'{name} has shape {x.shape}; expected a non-empty 1-D array')
    if not np.all(np.isfinite(x)):
        raise ComfortError(f'{name} holds {np.count_nonzero(~np.isfinite(x))} non-finite '
                          'samples; expected finite accelerations in m/s^2')
    return x


def check_positive(value: float, name: str, unit: str) -> float:
    """Return ``value`` as float if finite and > 0, else raise the matching error."""
    return errors.check_positive(value, name, unit=unit,
                                 error=ComfortError if name == 'fs' else ComfortError)


def rms(accel: ArrayLike) -> float:
    """Root mean square, [ (1/T) integral a^2 dt ]^(1/2) (ISO 2631-1 Eq. 1 for a_w)."""
    x = as_signal(accel)
    return math.sqrt(float(np.mean(x * x)))


weighted_rms = rms  # a_w: the r.m.s. of the weighted signal


def vdv(weighted_accel: ArrayLike, fs: float) -> float:
    """Vibration dose value [ integral a_w^4 dt ]^(1/4) in m/s^1.75 (ISO 2631-1 Eq. 5)."""
    x = as_signal(weighted_accel, 'weighted_accel')
    fs = check_positive(fs, 'fs', 'Hz')
    squared = x * x
    return float(np.sum(squared * squared) / fs) ** 0.25


def peak(accel: ArrayLike) -> float:
    """Largest absolute sample."""
    return float(np.max(np.abs(as_signal(accel))))


def crest_factor(weighted_accel: ArrayLike) -> float:
    """Peak |a_w| over the r.m.s. a_w; NaN for an all-zero signal (ISO 2631-1 §6.2)."""
    value = rms(weighted_accel)
    return peak(weighted_accel) / value if value > 0.0 else math.nan


def exponential_decay(fs: float, tau: float) -> float:
    """Per-sample decay e^(-dt / tau) of the exponential running mean square."""
    return math.exp(-1.0 / (check_positive(fs, 'fs', 'Hz') * check_positive(tau, 'tau', 's')))


def running_rms(weighted_accel: ArrayLike, fs: float, tau: float = DEFAULT_TAU,
                method: str = 'exponential') -> np.ndarray:
    """Running r.m.s. a_w(t0) at every sample (ISO 2631-1 §6.3.1), from rest.

    Parameters
    ----------
    weighted_accel : array_like
        Weighted acceleration a_w in m/s^2, 1-D.
    fs : float
        Sample rate in Hz.
    tau : float
        Integration time in s (1 s recommended).
    method : {'exponential', 'linear'}
        ``'linear'``: [ (1/tau) integral over (t0 - tau, t0] of a_w^2 ]^(1/2) (Eq. 2), the
        signal taken as zero before its start. ``'exponential'``: Eq. 3, as the recursion
        r[n] = d r[n-1] + (1 - d) a_w^2[n] with d = e^(-dt/tau), which is exact for a
        sample-held a_w^2 and has unit gain for a steady signal.

    Returns
    -------
    ndarray
        Running r.m.s., same length as the input.
    """
    x = as_signal(weighted_accel, 'weighted_accel')
    squared = x * x
    if method == 'exponential':
        decay = exponential_decay(fs, tau)
        mean_square = signal.lfilter([1.0 - decay], [1.0, -decay], squared)
    elif method == 'linear':
        window = max(1, round(check_positive(fs, 'fs', 'Hz') * check_positive(tau, 'tau', 's')))
        cumulative = np.concatenate(([0.0], np.cumsum(squared)))
        lagged = cumulative[np.maximum(np.arange(1, x.size + 1) - window, 0)]
        mean_square = (cumulative[1:] - lagged) / window
    else:
        raise ComfortError(f'running r.m.s. method {method!r} is unknown; expected one of '
                          f'{", ".join(RUNNING_RMS_METHODS)}')
    # Cumulative-sum differences can go a few ulp negative.
    return np.sqrt(np.maximum(mean_square, 0.0))


def mtvv(weighted_accel: ArrayLike, fs: float, tau: float = DEFAULT_TAU,
         method: str = 'exponential') -> float:
    """Maximum transient vibration value: max of :func:`running_rms` (ISO 2631-1 Eq. 4)."""
    return float(np.max(running_rms(weighted_accel, fs, tau, method)))


def mtvv_ratio(mtvv_value: float, weighted_rms_value: float) -> float:
    """MTVV / a_w (ISO 2631-1 Eq. 7); NaN when a_w = 0."""
    return mtvv_value / weighted_rms_value if weighted_rms_value > 0.0 else math.nan


def vdv_ratio(vdv_value: float, weighted_rms_value: float, duration: float) -> float:
    """VDV / (a_w T^(1/4)) (ISO 2631-1 Eq. 8); NaN when a_w or T is 0."""
    scale = weighted_rms_value * duration ** 0.25 if duration > 0.0 else 0.0
    return vdv_value / scale if scale > 0.0 else math.nan


def additional_methods_needed(mtvv_ratio_value: float, vdv_ratio_value: float) -> bool:
    """True if MTVV/a_w > 1.5 or VDV/(a_w T^1/4) > 1.75 (ISO 2631-1 §6.3.3)."""
    return bool(mtvv_ratio_value > MTVV_RATIO_LIMIT or vdv_ratio_value > VDV_RATIO_LIMIT)
