"""Vertical absorbed power, *as implemented in Project Chrono* (not checked at the source).

Chrono's ``ChAbsorbed_Power_Vertical`` (``src/chrono/utils/ChFilters.cpp``) is the bilinear
transform of H(s) = 14.5 s (s + 44) / ((s + 63)(s^2 + 24 s + 750)) with the seat vertical
acceleration in ft/s^2 as input; the absorbed power is the mean square of its output, W.
The original Pradko & Lee coefficients were not available to check the absolute level.

Two evaluations of the same quantity (W):

* a record (time domain): :func:`absorbed_power_vertical`, the mean square of the bilinear
  filter's output, from rest;
* a spectrum (frequency domain): :func:`absorbed_power_from_spectrum`,
  P = integral K(f) S_a(f) df with K(f) = |H(j 2 pi f)|^2 (W per (m/s^2)^2, the exact
  analogue response) and S_a the one-sided acceleration PSD; or, for sinusoids of peak
  amplitude A_i, P = sum K(f_i) A_i^2 / 2.
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike
from scipy import signal

from . import metrics
from .spectrum import spectral_integral

FOOT = 0.3048  # m
ABSORBED_POWER_ZPK = (np.array([0.0, -44.0]),
                      np.concatenate(([-63.0], np.roots([1.0, 24.0, 750.0]))),
                      14.5)


def absorbed_power_response(freq_hz: ArrayLike) -> np.ndarray:
    """H(j 2 pi f) per m/s^2 of input (the ft/s^2 conversion included), sqrt(W) s^2/m."""
    freq = np.asarray(freq_hz, dtype=float)
    omega = 2 * math.pi * np.atleast_1d(freq).ravel()
    response = signal.freqs_zpk(*ABSORBED_POWER_ZPK, worN=omega)[1] / FOOT
    return response.reshape(freq.shape)


def absorbed_power_sos(fs: float) -> np.ndarray:
    """Bilinear absorbed-power filter at ``fs`` Hz, input in m/s^2."""
    fs = metrics.check_positive(fs, 'fs', 'Hz')
    zeros, poles, gain = signal.bilinear_zpk(*ABSORBED_POWER_ZPK, fs)
    return signal.zpk2sos(zeros, poles, gain / FOOT)


def absorbed_power_vertical(accel: ArrayLike, fs: float) -> float:
    """Average vertical absorbed power (W) of a seat acceleration record (m/s^2), from rest."""
    x = metrics.as_signal(accel)
    output = signal.sosfilt(absorbed_power_sos(fs), x)
    return float(np.mean(output * output))


def absorbed_power_coefficient(freq_hz: ArrayLike) -> np.ndarray:
    """K(f) = |H(j 2 pi f)|^2, W per (m/s^2)^2 r.m.s. of a sinusoid at f."""
    return np.abs(absorbed_power_response(freq_hz)) ** 2


def absorbed_power_from_spectrum(freq_hz: ArrayLike, amplitude_or_psd: ArrayLike,
                                 kind: str = 'psd') -> float | np.ndarray:
    """Vertical absorbed power (W) of a seat acceleration spectrum, exact analogue K(f).

    Parameters
    ----------
    freq_hz : array_like
        Frequencies in Hz, 1-D, >= 0; strictly increasing for ``kind='psd'``.
    amplitude_or_psd : array_like
        ``'psd'``: one-sided acceleration PSD S_a(f), (m/s^2)^2/Hz; P = integral K S_a df
        (trapezoidal rule on the given grid). ``'amplitude'``: peak amplitudes A_i (m/s^2)
        of sinusoids at ``freq_hz``; P = sum K(f_i) A_i^2 / 2. Frequency runs along the last
        axis; leading axes are evaluated independently.
    kind : {'psd', 'amplitude'}

    Returns
    -------
    float or ndarray
        P in W (an array for leading axes).
    """
    freq = np.asarray(freq_hz, dtype=float)
    power = spectral_integral(freq, amplitude_or_psd, absorbed_power_coefficient(freq), kind)
    return float(power) if np.ndim(power) == 0 else power
