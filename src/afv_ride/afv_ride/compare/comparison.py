"""Compare two acceleration signals: stamp alignment, cross-correlation lag, common
resampling over the overlap, per-signal and joint figures, PSDs."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from scipy import signal

from afv_ride.compare.alignment import estimate_lag
from afv_ride.compare.errors import CompareError
from afv_ride.compare.figures import signal_figures
from afv_ride.compare.resampling import UniformSeries, common_grid
from afv_ride.compare.result import ComparisonResult, PowerSpectra, SignalSummary
from afv_ride.compare.sensor import apply_highpass
from afv_ride.compare.sources import AccelerationSignal, load_signal

DEFAULT_MAX_LAG_S = 0.5
STAMP_MODES = ('auto', 'absolute', 'start')


def _summary(sig: AccelerationSignal) -> SignalSummary:
    return SignalSummary(sig.source, sig.topic, sig.sample_rate, int(sig.time.size),
                         float(sig.time[0]), float(sig.time[-1]))


def _stamp_offset(a: AccelerationSignal, b: AccelerationSignal, stamps: str) -> tuple[str, float]:
    if stamps not in STAMP_MODES:
        raise CompareError(f'stamps: expected one of {", ".join(STAMP_MODES)}, got {stamps!r}')
    overlap = min(a.time[-1], b.time[-1]) - max(a.time[0], b.time[0])
    if stamps == 'absolute' or (stamps == 'auto' and overlap > 0.0):
        return 'absolute', 0.0
    return 'start', float(a.time[0] - b.time[0])


def _overlap_grid(series_a: UniformSeries, series_b: UniformSeries, shift: float,
                  rate: float) -> np.ndarray:
    """Grid in B's times where A (read at t + shift) and B both have samples."""
    start = max(series_a.start - shift, series_b.start)
    end = min(series_a.end - shift, series_b.end)
    return common_grid(start, end, rate)


def _spectra(a: np.ndarray, b: np.ndarray, rate: float) -> PowerSpectra:
    segment = int(min(a.size, 2 ** max(4, round(math.log2(rate)))))
    freq, psd_a = signal.welch(a, fs=rate, nperseg=segment)
    _, psd_b = signal.welch(b, fs=rate, nperseg=segment)
    return PowerSpectra(freq, psd_a, psd_b)


def _gain(a: np.ndarray, b: np.ndarray) -> float:
    a0, b0 = a - a.mean(), b - b.mean()
    denominator = float(np.dot(b0, b0))
    return float(np.dot(a0, b0) / denominator) if denominator > 0.0 else math.nan


def _correlation(a: np.ndarray, b: np.ndarray) -> float:
    if np.std(a) == 0.0 or np.std(b) == 0.0:
        return math.nan
    return float(np.corrcoef(a, b)[0, 1])


def compare_signals(a: AccelerationSignal, b: AccelerationSignal, *, align: bool = True,
                    max_lag_s: float | None = DEFAULT_MAX_LAG_S, rate_hz: float | None = None,
                    stamps: str = 'auto', weighting: str = 'Wk',
                    highpass_b_hz: float | None = None,
                    highpass_b_order: int = 1) -> ComparisonResult:
    """Compare A with B (B is the reference: ratios are A over B, ``lag_s`` is A behind B).

    1. Stamps: ``'absolute'`` uses them as recorded; ``'start'`` lines up the first samples;
       ``'auto'`` is absolute if the intervals overlap, else start.
    2. Both are anti-aliased to ``rate_hz`` (default: the lower of the two rates).
    3. With ``align``, the lag within +/- ``max_lag_s`` (None: any) is estimated by
       cross-correlation over the overlap (parabolic sub-sample peak) and A is shifted by it.
    4. Figures, joint figures and Welch PSDs over the overlap of the aligned signals.

    ``highpass_b_hz`` passes B (a simulation) through a causal Butterworth high-pass of
    ``highpass_b_order`` first: the roll-off of the sensor that recorded A (see ``sensor``).
    """
    summary_b = _summary(b)
    if highpass_b_hz is not None:
        b = apply_highpass(b, highpass_b_hz, highpass_b_order)
    rate = min(a.sample_rate, b.sample_rate) if rate_hz is None else float(rate_hz)
    if not math.isfinite(rate) or rate <= 0.0:
        raise CompareError(f'rate: expected a finite rate > 0 Hz, got {rate_hz!r}')
    if max_lag_s is not None and not (math.isfinite(max_lag_s) and max_lag_s >= 0.0):
        raise CompareError(f'max_lag_s: expected a finite number >= 0 s, got {max_lag_s!r}')
    mode, offset = _stamp_offset(a, b, stamps)
    series_a = UniformSeries(a.time, a.accel, rate)
    series_b = UniformSeries(b.time, b.accel, rate)
    lag = 0.0
    lag_correlation = math.nan
    at_limit = False
    if align:
        grid = _overlap_grid(series_a, series_b, offset, rate)
        estimate = estimate_lag(series_a(grid, offset), series_b(grid), rate, max_lag_s)
        lag, lag_correlation, at_limit = (estimate.lag_s, estimate.peak_correlation,
                                          estimate.at_search_limit)
    shift = offset + lag
    grid = _overlap_grid(series_a, series_b, shift, rate)
    accel_a, accel_b = series_a(grid, shift), series_b(grid)
    figures_a = signal_figures(accel_a, rate, weighting)
    figures_b = signal_figures(accel_b, rate, weighting)
    ratio = (figures_a.weighted_rms / figures_b.weighted_rms if figures_b.weighted_rms > 0.0
             else math.nan)
    return ComparisonResult(
        a=_summary(a), b=summary_b, figures_a=figures_a, figures_b=figures_b, rate_hz=rate,
        start_s=float(grid[0]), end_s=float(grid[-1]), stamp_alignment=mode,
        stamp_offset_s=offset, aligned=align, lag_s=float(lag), lag_correlation=lag_correlation,
        lag_at_search_limit=at_limit, max_lag_s=max_lag_s if align else None,
        correlation=_correlation(accel_a, accel_b),
        difference_rms=float(np.sqrt(np.mean((accel_a - accel_b) ** 2))),
        weighted_rms_ratio=ratio, gain_least_squares=_gain(accel_a, accel_b),
        weighting=weighting, highpass_b_hz=highpass_b_hz,
        highpass_b_order=highpass_b_order if highpass_b_hz is not None else None, spectra=_spectra(accel_a, accel_b, rate), time=grid,
        accel_a=accel_a, accel_b=accel_b)


def compare_sources(source_a: str | Path, source_b: str | Path, *, topic_a: str | None = None,
                    topic_b: str | None = None, text_rate_hz: float | None = None,
                    **options) -> ComparisonResult:
    """:func:`compare_signals` on two bags or text files (see :func:`load_signal`);
    ``text_rate_hz`` is the sample rate of one-column text files without one in the header."""
    return compare_signals(load_signal(source_a, topic_a, text_rate_hz),
                           load_signal(source_b, topic_b, text_rate_hz), **options)
