"""Frequency-domain weighted r.m.s. (for optimisation on spectra, no time signal)."""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .errors import ComfortError
from .weighting import weighting_response

SPECTRUM_KINDS = ('psd', 'amplitude')


def weighted_rms_from_spectrum(freq_hz: ArrayLike, amplitude_or_psd: ArrayLike,
                               weighting: str | None = 'Wk',
                               kind: str = 'psd') -> float | np.ndarray:
    """Weighted r.m.s. a_w from an acceleration spectrum, with the exact analogue |W(f)|.

    Parameters
    ----------
    freq_hz : array_like
        Frequencies in Hz, 1-D, >= 0; increasing for ``kind='psd'``.
    amplitude_or_psd : array_like
        ``'psd'``: one-sided acceleration PSD S_a(f) in (m/s^2)^2/Hz;
        a_w^2 = integral |W(f)|^2 S_a(f) df (trapezoidal rule on the given grid).
        ``'amplitude'``: peak amplitudes A_i in m/s^2 of sinusoids at ``freq_hz``;
        a_w^2 = sum |W(f_i)|^2 A_i^2 / 2.
        Frequency runs along the last axis; leading axes are evaluated independently.
    weighting : str or None
        Weighting name; ``None`` for unweighted.
    kind : {'psd', 'amplitude'}

    Returns
    -------
    float or ndarray
        a_w in m/s^2 (an array for leading axes).
    """
    freq = np.asarray(freq_hz, dtype=float)
    gain_squared = (np.ones_like(freq) if weighting is None
                    else np.abs(weighting_response(weighting, freq)) ** 2)
    mean_square = spectral_integral(freq, amplitude_or_psd, gain_squared, kind)
    result = np.sqrt(mean_square)
    return float(result) if result.ndim == 0 else result


def spectral_integral(freq_hz: ArrayLike, amplitude_or_psd: ArrayLike, gain: ArrayLike,
                      kind: str = 'psd') -> float | np.ndarray:
    """Integral of ``gain(f)`` over an acceleration spectrum, checked.

    ``'psd'``: integral gain S_a df (trapezoidal rule on the grid; ``freq_hz`` strictly
    increasing); ``'amplitude'``: sum gain(f_i) A_i^2 / 2 for sinusoids of peak amplitude A_i.
    Frequency runs along the last axis of ``amplitude_or_psd``; ``gain`` is on ``freq_hz``.
    Shared by the weighted r.m.s. (gain |W|^2) and the absorbed power (gain K(f)).
    """
    freq = np.asarray(freq_hz, dtype=float)
    values = np.asarray(amplitude_or_psd, dtype=float)
    if freq.ndim != 1 or values.ndim == 0 or values.shape[-1] != freq.size or freq.size == 0:
        raise ComfortError(f'spectrum of shape {values.shape} on frequencies of shape '
                          f'{freq.shape}; expected the last axis to match a 1-D frequency grid')
    if not (np.all(np.isfinite(freq)) and np.all(np.isfinite(values))) or np.any(freq < 0):
        raise ComfortError('freq_hz and amplitude_or_psd must be finite, with freq_hz >= 0')
    if kind == 'psd':
        if freq.size < 2 or np.any(np.diff(freq) <= 0):
            raise ComfortError('freq_hz for a PSD must hold >= 2 strictly increasing values')
        if np.any(values < 0):
            raise ComfortError('a PSD cannot be negative; got a value < 0 in amplitude_or_psd')
        return np.trapezoid(gain * values, freq, axis=-1)
    if kind == 'amplitude':
        return np.sum(gain * values * values, axis=-1) / 2.0
    raise ComfortError(f'spectrum kind {kind!r} is unknown; expected one of '
                      f'{", ".join(SPECTRUM_KINDS)}')
