"""The result of a comparison of two acceleration signals A and B."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from afv_dynamics.comfort import SignalFigures


@dataclass(frozen=True)
class SignalSummary:
    """Where a signal came from and how it was sampled before resampling."""

    source: str
    topic: str | None
    sample_rate_hz: float
    sample_count: int
    start_s: float
    end_s: float

    def to_dict(self) -> dict[str, Any]:
        return {'source': self.source, 'topic': self.topic,
                'sample_rate_hz': self.sample_rate_hz, 'sample_count': self.sample_count,
                'start_s': self.start_s, 'end_s': self.end_s}


@dataclass(frozen=True)
class PowerSpectra:
    """Welch PSDs of A and B in (m/s^2)^2/Hz at ``frequency_hz``."""

    frequency_hz: np.ndarray
    a: np.ndarray
    b: np.ndarray

    def to_dict(self) -> dict[str, list[float]]:
        return {'frequency_hz': self.frequency_hz.tolist(), 'a': self.a.tolist(),
                'b': self.b.tolist()}


@dataclass(frozen=True)
class ComparisonResult:
    """A vs B after alignment, on a common grid of ``rate_hz`` over ``start_s..end_s``
    (times of B; A's samples are taken at t + lag_s + stamp_offset_s of its own stamps).
    """

    a: SignalSummary
    b: SignalSummary
    figures_a: SignalFigures
    figures_b: SignalFigures
    rate_hz: float
    start_s: float
    end_s: float
    stamp_alignment: str          # 'absolute' (stamps as recorded) or 'start' (first samples)
    stamp_offset_s: float         # subtracted from A's stamps before the lag estimate
    stamp_reason: str             # why the stamps were used so (a common clock or not)
    aligned: bool                 # a cross-correlation lag was estimated and applied
    lag_s: float                  # delay of A behind B (> 0: A lags B); 0 if not aligned
    lag_correlation: float        # Pearson correlation at the lag peak (NaN if not aligned)
    lag_at_search_limit: bool     # the peak lies on +/- max_lag_s (widen the search)
    max_lag_s: float | None       # None: every lag the records allow
    lag_search_s: tuple[float, float] | None   # lags searched, s (None if not aligned)
    alignment_peak_ratio: float   # best / next-best correlation peak (inf: no other; NaN)
    alignment_next_peak_lag_s: float | None    # lag of the next-best peak, s
    alignment_confident: bool     # False: lag and every joint figure may be wrong
    alignment_reason: str         # why (thresholds in afv_data.compare.alignment)
    correlation: float            # Pearson coefficient of A and B on the common grid
    difference_rms: float         # r.m.s. of A - B, m/s^2
    weighted_rms_ratio: float     # a_w(A) / a_w(B)
    gain_least_squares: float     # g minimising |A - g B|^2 (mean removed)
    weighting: str
    highpass_b_hz: float | None   # sensor high-pass applied to B first (None: none)
    highpass_b_order: int | None
    spectra: PowerSpectra
    time: np.ndarray = field(repr=False)      # common grid, s (B's time base)
    accel_a: np.ndarray = field(repr=False)   # A aligned on ``time``
    accel_b: np.ndarray = field(repr=False)

    @property
    def sample_count(self) -> int:
        return int(self.time.size)

    def to_dict(self, include_spectra: bool = True) -> dict[str, Any]:
        """JSON-ready summary (time histories are left out; spectra optional)."""
        values: dict[str, Any] = {
            'a': self.a.to_dict(), 'b': self.b.to_dict(),
            'figures_a': self.figures_a.to_dict(), 'figures_b': self.figures_b.to_dict(),
            'rate_hz': self.rate_hz, 'start_s': self.start_s, 'end_s': self.end_s,
            'sample_count': self.sample_count, 'stamp_alignment': self.stamp_alignment,
            'stamp_offset_s': self.stamp_offset_s, 'stamp_reason': self.stamp_reason,
            'aligned': self.aligned, 'lag_s': self.lag_s, 'lag_correlation': self.lag_correlation,
            'lag_at_search_limit': self.lag_at_search_limit, 'max_lag_s': self.max_lag_s,
            'lag_search_s': None if self.lag_search_s is None else list(self.lag_search_s),
            'alignment_confident': self.alignment_confident,
            'alignment_reason': self.alignment_reason,
            'alignment_peak_ratio': self.alignment_peak_ratio,
            'alignment_next_peak_lag_s': self.alignment_next_peak_lag_s,
            'correlation': self.correlation, 'difference_rms': self.difference_rms,
            'weighted_rms_ratio': self.weighted_rms_ratio,
            'gain_least_squares': self.gain_least_squares, 'weighting': self.weighting,
            'highpass_b_hz': self.highpass_b_hz, 'highpass_b_order': self.highpass_b_order}
        if include_spectra:
            values['psd'] = self.spectra.to_dict()
        return values
