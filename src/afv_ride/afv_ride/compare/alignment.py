"""Delay of one signal behind another from the peak of their cross-correlation."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import signal

from afv_ride.compare.errors import CompareError


@dataclass(frozen=True)
class LagEstimate:
    """``lag_s`` > 0 when A lags B, i.e. a(t) ~ b(t - lag_s)."""

    lag_s: float
    peak_correlation: float   # normalised correlation at the integer peak, -1..1
    at_search_limit: bool     # the peak lies on +/- max_lag: widen the search


def parabolic_offset(left: float, centre: float, right: float) -> float:
    """Vertex of the parabola through (-1, left), (0, centre), (1, right), in samples."""
    curvature = left - 2.0 * centre + right
    if curvature >= 0.0:
        return 0.0
    return 0.5 * (left - right) / curvature


def estimate_lag(a: np.ndarray, b: np.ndarray, rate: float,
                 max_lag_s: float | None = None) -> LagEstimate:
    """Delay of ``a`` behind ``b`` (same rate, same time grid), sub-sample by parabolic
    interpolation of the correlation peak, searched within +/- ``max_lag_s`` (default: all).

    Means are removed over the whole overlap first; for a pulse with a non-zero mean the
    remaining pedestal biases the peak slightly towards 0 when |lag| is not << the record.
    """
    a = np.asarray(a, float) - np.mean(a)
    b = np.asarray(b, float) - np.mean(b)
    energy = math.sqrt(float(np.dot(a, a)) * float(np.dot(b, b)))
    if energy == 0.0:
        raise CompareError('lag estimate: a signal is constant over the overlap; '
                           'use --no-align')
    correlation = signal.correlate(a, b, mode='full')
    lags = signal.correlation_lags(a.size, b.size, mode='full')
    limit = lags.size if max_lag_s is None else int(math.floor(max_lag_s * rate + 1e-9))
    window = np.flatnonzero(np.abs(lags) <= limit)
    index = window[np.argmax(correlation[window])]
    offset = 0.0
    if window[0] < index < window[-1]:
        offset = parabolic_offset(*correlation[index - 1:index + 2])
    at_limit = max_lag_s is not None and abs(lags[index]) >= limit
    return LagEstimate(lag_s=float((lags[index] + offset) / rate),
                       peak_correlation=float(correlation[index] / energy),
                       at_search_limit=bool(at_limit))
