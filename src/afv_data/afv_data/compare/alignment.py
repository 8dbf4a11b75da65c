"""Delay of one signal behind another from the peak of their cross-correlation, and how
sure that delay is (the peak's normalised correlation, its ratio to the next-best peak).

The whole of both records is correlated (FFT, ``scipy.signal.correlate``), so any lag
the records allow is searched; ``max_lag_s`` narrows the search when the caller knows
better.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import signal

from afv_data.compare.errors import CompareError

#: Below this Pearson correlation at the chosen lag the alignment is not trusted: two
#: recordings of one ride correlate far better (the shipped synthetic recording against the
#: model, with its sensor noise and hum: 0.99), while independent records of a few seconds
#: reach 0.2-0.47 at their best lag by chance (more for narrow-band ones).
MIN_PEAK_CORRELATION = 0.5
#: Below this ratio of the best peak's correlation to the next-best one (outside the main
#: lobe) the alignment is ambiguous: a periodic record fits as well one period away (ratio
#: 1.00 for a tone), independent records have many near-equal chance peaks (0.65-1.13);
#: the shipped two-wave paper-track recording stands at 1.16 (its next-best peak, one wave
#: away, fits at 0.86), a broadband lagged copy at 6 or more.
MIN_PEAK_RATIO = 1.1
#: Lags whose overlap holds fewer samples are not searched (the figures need 16).
MIN_OVERLAP_SAMPLES = 16
#: A lag that keeps less than this fraction of the best lag's overlap is no rival: over a
#: short overlap a correlation is high by chance.
MIN_RIVAL_OVERLAP_FRACTION = 0.5


@dataclass(frozen=True)
class LagEstimate:
    """``lag_s`` > 0 when A lags B, i.e. a(t) ~ b(t - lag_s)."""

    lag_s: float
    peak_correlation: float   # Pearson correlation over the overlap at the integer peak, -1..1
    at_search_limit: bool     # the peak lies on +/- max_lag: widen the search
    peak_ratio: float = math.inf        # peak_correlation / that of the next-best peak
    next_peak_lag_s: float | None = None    # where the next-best peak is (None: none)
    search_s: tuple[float, float] = (-math.inf, math.inf)   # lags searched, s

    def judge(self, max_lag_s: float | None = None) -> tuple[bool, str]:
        """(confident, why): the thresholds above, and the peak off the search limit."""
        doubt = self._doubt(max_lag_s)
        if doubt is not None:
            return False, doubt
        other = (f'{self.peak_ratio:.3g} times that of the next-best peak (lag '
                 f'{self.next_peak_lag_s * 1e3:+.1f} ms; >= {MIN_PEAK_RATIO:g})'
                 if self.next_peak_lag_s is not None else 'no other peak in the lags searched')
        return True, (f'peak correlation {self.peak_correlation:.4f} (>= '
                      f'{MIN_PEAK_CORRELATION:g}), {other}')

    def _doubt(self, max_lag_s: float | None) -> str | None:
        if self.at_search_limit:
            limit = f' (+/-{max_lag_s:g} s)' if max_lag_s is not None else ''
            return (f'the correlation peak lies on the --max-lag-s limit{limit}: the true lag '
                    'may be outside; widen --max-lag-s')
        if not self.peak_correlation >= MIN_PEAK_CORRELATION:
            return (f'peak correlation {self.peak_correlation:.4f} is below '
                    f'{MIN_PEAK_CORRELATION:g}: A and B hardly correlate at any lag searched '
                    '(unrelated records, or too different to align by content)')
        if self.peak_ratio < MIN_PEAK_RATIO:
            where = ('' if self.next_peak_lag_s is None
                     else f' at lag {self.next_peak_lag_s * 1e3:+.1f} ms')
            return (f'the next-best correlation peak{where} is {1 / self.peak_ratio:.2f} of '
                    f'the best (ratio {self.peak_ratio:.3g} < {MIN_PEAK_RATIO:g}): the '
                    'alignment is ambiguous (a periodic signal?); give --max-lag-s or --stamps')
        return None


def parabolic_offset(left: float, centre: float, right: float) -> float:
    """Vertex of the parabola through (-1, left), (0, centre), (1, right), in samples."""
    curvature = left - 2.0 * centre + right
    if curvature >= 0.0:
        return 0.0
    return 0.5 * (left - right) / curvature


def _centred(x: np.ndarray) -> np.ndarray:
    """Mean removed and scaled to max |x| = 1: no overflow or underflow in the products."""
    x = np.asarray(x, float)
    x = x - np.mean(x)
    scale = float(np.max(np.abs(x))) if x.size else 0.0
    if scale == 0.0:
        raise CompareError('lag estimate: a signal is constant; use --no-align')
    return x / scale


def _window_sums(x: np.ndarray, first: np.ndarray, stop: np.ndarray) -> np.ndarray:
    """sum(x[first[i]:stop[i]]) for every i, from one cumulative sum."""
    cumulative = np.concatenate(([0.0], np.cumsum(x)))
    return cumulative[stop] - cumulative[first]


def _correlation_by_lag(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, ...]:
    """For every integer lag k of a[n + k] against b[n]: the lag, the sum of products (FFT),
    the number of samples in common and their Pearson correlation (NaN where undefined).
    """
    steps = signal.correlation_lags(a.size, b.size, mode='full')
    products = signal.correlate(a, b, mode='full')
    first_a = np.maximum(0, steps)
    stop_a = np.minimum(a.size, b.size + steps)
    first_b, stop_b = first_a - steps, stop_a - steps
    count = stop_a - first_a
    with np.errstate(divide='ignore', invalid='ignore'):
        sum_a, sum_b = _window_sums(a, first_a, stop_a), _window_sums(b, first_b, stop_b)
        var_a = _window_sums(a * a, first_a, stop_a) - sum_a ** 2 / count
        var_b = _window_sums(b * b, first_b, stop_b) - sum_b ** 2 / count
        pearson = (products - sum_a * sum_b / count) / np.sqrt(var_a * var_b)
    pearson[~((var_a > 0.0) & (var_b > 0.0))] = np.nan
    return steps, products, count, np.clip(pearson, -1.0, 1.0)


def estimate_lag(a: np.ndarray, b: np.ndarray, rate: float, max_lag_s: float | None = None,
                 start_offset_s: float = 0.0) -> LagEstimate:
    """Delay of ``a`` behind ``b``, both sampled at ``rate`` Hz, ``a[0]`` taken
    ``start_offset_s`` after ``b[0]`` (lengths may differ).

    Every lag with at least :data:`MIN_OVERLAP_SAMPLES` in common is searched, within
    +/- ``max_lag_s`` if given; sub-sample by parabolic interpolation of the peak. Means
    are removed over each whole record first; for a pulse with a non-zero mean the
    remaining pedestal biases the peak slightly towards 0 when |lag| is not << the record.
    The peak is the largest sum of products (every sample counts once); its correlation is
    the Pearson coefficient over the samples in common. The next-best peak is the largest
    such coefficient at a lag outside the main lobe (the lags around the peak where it
    stays positive) that keeps at least :data:`MIN_RIVAL_OVERLAP_FRACTION` of the peak's
    overlap.
    """
    a, b = _centred(a), _centred(b)
    steps, correlation, count, pearson = _correlation_by_lag(a, b)
    lags = start_offset_s + steps / rate
    enough = count >= min(MIN_OVERLAP_SAMPLES, a.size, b.size)
    searched = enough if max_lag_s is None else enough & (np.abs(lags) <= max_lag_s + 1e-9)
    window = np.flatnonzero(searched)
    if window.size == 0:
        raise CompareError(f'lag estimate: no lag within +/-{max_lag_s:g} s leaves '
                           f'{MIN_OVERLAP_SAMPLES} samples in common; widen --max-lag-s')
    index = int(window[np.argmax(correlation[window])])
    offset = 0.0
    if window[0] < index < window[-1]:
        offset = parabolic_offset(*correlation[index - 1:index + 2])
    # on the limit: at an end of the window that only max_lag_s closes
    at_limit = ((index == window[0] and index > 0 and enough[index - 1])
                or (index == window[-1] and index + 1 < enough.size and enough[index + 1]))
    best = float(pearson[index])
    # main lobe: from the peak out to the first lag on each side where it is <= 0
    non_positive = window[~(pearson[window] > 0.0)]
    left = non_positive[non_positive < index]
    right = non_positive[non_positive > index]
    lobe_start = left[-1] if left.size else window[0] - 1
    lobe_end = right[0] if right.size else window[-1] + 1
    rivals = window[((window <= lobe_start) | (window >= lobe_end))
                    & (count[window] >= MIN_RIVAL_OVERLAP_FRACTION * count[index])
                    & np.isfinite(pearson[window])]
    ratio, next_lag = math.inf, None
    if rivals.size:
        second = int(rivals[np.argmax(pearson[rivals])])
        if pearson[second] > 0.0:
            ratio = best / float(pearson[second])
            next_lag = float(lags[second])
    return LagEstimate(lag_s=float(start_offset_s + (steps[index] + offset) / rate),
                       peak_correlation=best, at_search_limit=bool(at_limit),
                       peak_ratio=ratio, next_peak_lag_s=next_lag,
                       search_s=(float(lags[window[0]]), float(lags[window[-1]])))
