"""Per-signal figures: unweighted r.m.s./peak/crest factor and the ISO 2631-1 weighted ones
(from :mod:`afv_dynamics.comfort`).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from scipy import signal

from afv_dynamics import comfort


@dataclass(frozen=True)
class SignalFigures:
    """Figures of one acceleration record (m/s^2; VDV in m/s^1.75)."""

    rms: float                    # r.m.s. of the signal as given
    peak: float                   # max |a|
    crest_factor: float           # peak / rms
    weighted_rms: float           # a_w (ISO 2631-1 Eq. 1) with ``weighting``
    weighted_peak: float
    weighted_crest_factor: float  # ISO 2631-1 §6.2 crest factor (of the weighted signal)
    vdv: float                    # Eq. 5
    mtvv: float                   # Eq. 4, running r.m.s. tau = 1 s
    duration_s: float

    def to_dict(self) -> dict[str, float]:
        return dataclasses.asdict(self)


def weighting_rate(name: str, rate: float) -> tuple[int, float]:
    """Integer upsampling factor (and resulting rate) that meets the weighting's minimum rate."""
    factor = max(1, math.ceil(comfort.minimum_sample_rate(name) / rate - 1e-9))
    return factor, rate * factor


def signal_figures(accel: np.ndarray, rate: float, weighting: str = 'Wk') -> SignalFigures:
    """Figures of ``accel`` sampled at ``rate`` Hz; weighted from rest, upsampled first
    (``resample_poly``) when ``rate`` is below the weighting filter's minimum rate.

    Computed on ``accel`` / max |accel| and scaled back (every figure is of degree 1 or 0 in
    the signal), so squares and fourth powers neither overflow nor underflow.
    """
    accel = comfort.metrics.as_signal(accel)
    scale = float(np.max(np.abs(accel))) or 1.0
    unit = accel / scale
    factor, fs = weighting_rate(weighting, rate)
    upsampled = unit if factor == 1 else signal.resample_poly(unit, factor, 1, padtype='line')
    weighted = comfort.figures_of_weighted(comfort.apply_weighting(weighting, upsampled, fs), fs)
    return SignalFigures(
        rms=scale * comfort.rms(unit), peak=scale * comfort.peak(unit),
        crest_factor=comfort.crest_factor(unit), weighted_rms=scale * weighted.weighted_rms,
        weighted_peak=scale * weighted.peak, weighted_crest_factor=weighted.crest_factor,
        vdv=scale * weighted.vdv, mtvv=scale * weighted.mtvv, duration_s=float(accel.size / rate))
