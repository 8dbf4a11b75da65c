"""Compare two acceleration signals: stamp alignment, cross-correlation lag (and how sure
it is), common resampling over the overlap, per-signal and joint figures, PSDs.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from scipy import signal

from afv_data.compare.alignment import LagEstimate, estimate_lag
from afv_data.compare.errors import CompareError
from afv_data.compare.options import DEFAULT_HIGHPASS_ORDER, DEFAULT_WEIGHTING, STAMP_MODES
from afv_data.compare.resampling import UniformSeries, common_grid
from afv_data.compare.result import ComparisonResult, PowerSpectra, SignalSummary
from afv_data.compare.sensor import apply_highpass
from afv_data.compare.sources import AccelerationSignal, load_signal
from afv_dynamics.comfort import signal_figures

#: Largest |acceleration| taken as a measurement, m/s^2 (about 100 000 g, the range of
#: shock accelerometers). Beyond it a value is a unit or file error, and squares of values
#: past ~1e154 overflow: the figures would be inf/NaN with numpy warnings.
MAX_ACCELERATION_M_S2 = 1e6
STANDARD_GRAVITY = 9.80665


def _summary(sig: AccelerationSignal) -> SignalSummary:
    return SignalSummary(sig.source, sig.topic, sig.sample_rate, int(sig.time.size),
                         float(sig.time[0]), float(sig.time[-1]))


def _check_magnitude(sig: AccelerationSignal, name: str) -> None:
    index = int(np.argmax(np.abs(sig.accel)))
    value = float(sig.accel[index])
    if abs(value) > MAX_ACCELERATION_M_S2:
        raise CompareError(
            f'{name} ({sig.label or "signal"}): acceleration {value:.6g} m/s^2 at t = '
            f'{sig.time[index]:.6g} s is beyond +/-{MAX_ACCELERATION_M_S2:g} m/s^2 '
            f'({MAX_ACCELERATION_M_S2 / STANDARD_GRAVITY:.0f} g): not a seat acceleration; '
            'check the values and units of the source')


def shared_clock(a: AccelerationSignal, b: AccelerationSignal) -> str | None:
    """What says that the stamps of A and B are one clock (None: nothing does).

    Only the sources can say so: both from the same recording (one bag, one file) or from
    bags of the same graph run (the same ``run_id`` in their ``run_metadata``); see
    :attr:`AccelerationSignal.clock`. File modification times are no common clock.
    """
    if a.clock is not None and a.clock == b.clock:
        return a.clock
    return None


def _stamp_offset(a: AccelerationSignal, b: AccelerationSignal,
                  stamps: str) -> tuple[str, float, str, bool]:
    """(mode, offset subtracted from A's stamps, why, stamps are a known common clock)."""
    if stamps not in STAMP_MODES:
        raise CompareError(f'stamps: expected one of {", ".join(STAMP_MODES)}, got {stamps!r}')
    start_offset = float(a.time[0] - b.time[0])
    overlap = min(a.time[-1], b.time[-1]) - max(a.time[0], b.time[0])
    if stamps == 'absolute':
        if overlap <= 0.0:
            raise CompareError(
                f'--stamps absolute: the stamps of A ({a.time[0]:.6f}..{a.time[-1]:.6f} s) and '
                f'B ({b.time[0]:.6f}..{b.time[-1]:.6f} s) do not overlap, so they are not one '
                'clock; use --stamps start or auto')
        return 'absolute', 0.0, 'stamps taken as one clock (--stamps absolute)', True
    if stamps == 'start':
        return 'start', start_offset, 'first samples lined up (--stamps start)', True
    clock = shared_clock(a, b)
    if clock is not None and overlap > 0.0:
        return 'absolute', 0.0, f'stamps on one clock: both from {clock}', True
    if clock is not None:
        why = f'both from {clock}, but their stamp ranges do not overlap'
    else:
        why = ('nothing says the stamps share a clock (not one bag or file, no common '
               'run_metadata run_id; file times are no clock)')
    return 'start', start_offset, f'first samples lined up: {why}', False


def _overlap_grid(series_a: UniformSeries, series_b: UniformSeries, shift: float,
                  rate: float) -> np.ndarray:
    """Grid in B's times where A (read at t + shift) and B both have samples."""
    start = max(series_a.start - shift, series_b.start)
    end = min(series_a.end - shift, series_b.end)
    return common_grid(start, end, rate)


def _own_grid(series: UniformSeries, rate: float) -> np.ndarray:
    """The whole series on start + k / rate."""
    count = int(math.floor((series.end - series.start) * rate + 1e-6)) + 1
    return series(series.start + np.arange(count) / rate)


def _spectra(a: np.ndarray, b: np.ndarray, rate: float) -> PowerSpectra:
    segment = int(min(a.size, 2 ** max(4, round(math.log2(rate)))))
    freq, psd_a = signal.welch(a, fs=rate, nperseg=segment)
    _, psd_b = signal.welch(b, fs=rate, nperseg=segment)
    return PowerSpectra(freq, psd_a, psd_b)


def _unit(x: np.ndarray) -> tuple[np.ndarray, float]:
    """``x`` / max |x| and that scale (1 for zeros): products then neither overflow nor
    underflow.
    """
    scale = float(np.max(np.abs(x))) or 1.0
    return x / scale, scale


def _gain(a: np.ndarray, b: np.ndarray) -> float:
    (a, scale_a), (b, scale_b) = _unit(a - a.mean()), _unit(b - b.mean())
    denominator = float(np.dot(b, b))
    return scale_a / scale_b * float(np.dot(a, b)) / denominator if denominator > 0.0 else math.nan


def _correlation(a: np.ndarray, b: np.ndarray) -> float:
    a, b = _unit(a)[0], _unit(b)[0]
    if np.std(a) == 0.0 or np.std(b) == 0.0:
        return math.nan
    return float(np.corrcoef(a, b)[0, 1])


def _difference_rms(a: np.ndarray, b: np.ndarray) -> float:
    difference, scale = _unit(a - b)
    return scale * float(np.sqrt(np.mean(difference ** 2)))


def _content_lag(series_a: UniformSeries, series_b: UniformSeries, rate: float, offset: float,
                 max_lag_s: float | None, names: tuple[str, str]) -> LagEstimate:
    values_a, values_b = _own_grid(series_a, rate), _own_grid(series_b, rate)
    for name, values in zip(names, (values_a, values_b), strict=True):
        if np.ptp(values) == 0.0:
            raise CompareError(f'{name} is constant: there is no content to align by; '
                               'use --no-align')
    return estimate_lag(values_a, values_b, rate, max_lag_s,
                        start_offset_s=series_a.start - offset - series_b.start)


def compare_signals(a: AccelerationSignal, b: AccelerationSignal, *, align: bool = True,
                    max_lag_s: float | None = None, rate_hz: float | None = None,
                    stamps: str = STAMP_MODES[0], weighting: str = DEFAULT_WEIGHTING,
                    highpass_b_hz: float | None = None,
                    highpass_b_order: int = DEFAULT_HIGHPASS_ORDER) -> ComparisonResult:
    """Compare A with B (B is the reference: ratios are A over B, ``lag_s`` is A behind B).

    1. Stamps: ``'absolute'`` uses them as recorded; ``'start'`` lines up the first samples;
       ``'auto'`` is absolute if the sources say their stamps are one clock
       (:func:`shared_clock`) and they overlap, else start.
    2. Both are anti-aliased to ``rate_hz`` (default: the lower of the two rates).
    3. With ``align``, the lag (any the records allow, or within +/- ``max_lag_s``) is
       estimated by cross-correlating the whole records (parabolic sub-sample peak), A is
       shifted by it, and the alignment is judged (``alignment_confident``, with the
       reason): see :meth:`LagEstimate.judge`.
    4. Figures, joint figures and Welch PSDs over the overlap of the aligned signals.

    ``highpass_b_hz`` passes B (a simulation) through a causal Butterworth high-pass of
    ``highpass_b_order`` first: the roll-off of the sensor that recorded A (see ``sensor``).
    Accelerations beyond :data:`MAX_ACCELERATION_M_S2` are refused (one line naming them).
    """
    _check_magnitude(a, 'A')
    _check_magnitude(b, 'B')
    summary_b = _summary(b)
    if highpass_b_hz is not None:
        b = apply_highpass(b, highpass_b_hz, highpass_b_order)
    rate = min(a.sample_rate, b.sample_rate) if rate_hz is None else float(rate_hz)
    if not math.isfinite(rate) or rate <= 0.0:
        raise CompareError(f'rate: expected a finite rate > 0 Hz, got {rate_hz!r}')
    if max_lag_s is not None and not (math.isfinite(max_lag_s) and max_lag_s >= 0.0):
        raise CompareError(f'max_lag_s: expected a finite number >= 0 s, got {max_lag_s!r}')
    mode, offset, stamp_reason, clock_known = _stamp_offset(a, b, stamps)
    series_a = UniformSeries(a.time, a.accel, rate)
    series_b = UniformSeries(b.time, b.accel, rate)
    lag = 0.0
    estimate = None
    if align:
        estimate = _content_lag(series_a, series_b, rate, offset, max_lag_s,
                                (f'A ({a.label or "signal"})', f'B ({b.label or "signal"})'))
        lag = estimate.lag_s
        confident, reason = estimate.judge(max_lag_s)
    elif clock_known:
        confident, reason = True, f'not aligned by content (--no-align); {stamp_reason}'
    else:
        confident, reason = False, ('not aligned by content (--no-align), and the stamps are '
                                    'no known common clock: A and B are only lined up at '
                                    'their first samples')
    shift = offset + lag
    grid = _overlap_grid(series_a, series_b, shift, rate)
    accel_a, accel_b = series_a(grid, shift), series_b(grid)
    figures_a = signal_figures(accel_a, rate, weighting)
    figures_b = signal_figures(accel_b, rate, weighting)
    ratio = (figures_a.weighted_rms_m_s2 / figures_b.weighted_rms_m_s2
             if figures_b.weighted_rms_m_s2 > 0.0 else math.nan)
    return ComparisonResult(
        a=_summary(a), b=summary_b, figures_a=figures_a, figures_b=figures_b, rate_hz=rate,
        start_s=float(grid[0]), end_s=float(grid[-1]), stamp_alignment=mode,
        stamp_offset_s=offset, stamp_reason=stamp_reason, aligned=align, lag_s=float(lag),
        lag_correlation=estimate.peak_correlation if estimate else math.nan,
        lag_at_search_limit=bool(estimate and estimate.at_search_limit),
        max_lag_s=max_lag_s if align else None,
        lag_search_s=estimate.search_s if estimate else None,
        alignment_peak_ratio=estimate.peak_ratio if estimate else math.nan,
        alignment_next_peak_lag_s=estimate.next_peak_lag_s if estimate else None,
        alignment_confident=confident, alignment_reason=reason,
        correlation=_correlation(accel_a, accel_b),
        difference_rms=_difference_rms(accel_a, accel_b),
        weighted_rms_ratio=ratio, gain_least_squares=_gain(accel_a, accel_b),
        weighting=weighting, highpass_b_hz=highpass_b_hz,
        highpass_b_order=highpass_b_order if highpass_b_hz is not None else None,
        spectra=_spectra(accel_a, accel_b, rate), time=grid, accel_a=accel_a, accel_b=accel_b)


def compare_sources(source_a: str | Path, source_b: str | Path, *, topic_a: str | None = None,
                    topic_b: str | None = None, text_rate_hz: float | None = None,
                    **options) -> ComparisonResult:
    """:func:`compare_signals` on two bags or text files (see :func:`load_signal`);
    ``text_rate_hz`` is the sample rate of one-column text files without one in the header.
    """
    return compare_signals(load_signal(source_a, topic_a, text_rate_hz),
                           load_signal(source_b, topic_b, text_rate_hz), **options)
