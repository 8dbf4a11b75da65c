"""ISO 2631-1 frequency weightings: exact analogue response and bilinear digital filters.

The analogue definition (ISO 2631-1 Annex A, ISO 8041-1 Table 3) is a cascade of up to
four sections, each held here as a zpk triple in rad/s:

* band-limiting high-pass  Hh(s) = s^2 / (s^2 + sqrt(2) w1 s + w1^2)
* band-limiting low-pass   Hl(s) = w2^2 / (s^2 + sqrt(2) w2 s + w2^2)
* a-v transition           Ht(s) = (w4^2 / w3) (s + w3) / (s^2 + w4 s / Q4 + w4^2)
* upward step              Hs(s) = (s^2 + w5 s / Q5 + w5^2) / (s^2 + w6 s / Q6 + w6^2)

The digital filter maps each section separately with the bilinear transform (no
pre-warping, which makes the fit worse) and stacks the biquads as second-order sections.
The bilinear filter meets the ISO 8041-1 Table 5 tolerance (+12/-11 %, 0.63..63 Hz for Wk)
for fs >= 500 Hz = 5 f2. Lower rates raise :class:`ComfortError` rather than
upsampling silently: the caller decides how to resample (``scipy.signal.resample_poly``)
or uses the frequency-domain path (:func:`~.spectrum.weighted_rms_from_spectrum`).
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike
from scipy import signal

from .errors import ComfortError
from .parameters import canonical_name, minimum_sample_rate, weighting_parameters

Zpk = tuple[np.ndarray, np.ndarray, float]

_BUTTERWORTH_Q = 1.0 / math.sqrt(2.0)


def _quadratic_roots(omega: float, quality: float) -> np.ndarray:
    """Roots of s^2 + (omega / quality) s + omega^2."""
    return np.roots([1.0, omega / quality, omega * omega])


def analog_sections(name: str) -> list[Zpk]:
    """Analogue sections of a weighting as zpk triples (rad/s), in cascade order.

    Parameters
    ----------
    name : str
        Weighting name, e.g. ``'Wk'`` (case-insensitive), see ``WEIGHTING_NAMES``.

    Returns
    -------
    list of (zeros, poles, gain)
        High-pass, low-pass, then the a-v transition and the upward step when present.
    """
    par = weighting_parameters(name)
    w1, w2 = 2 * math.pi * par.f1, 2 * math.pi * par.f2
    sections: list[Zpk] = [
        (np.zeros(2), _quadratic_roots(w1, _BUTTERWORTH_Q), 1.0),
        (np.zeros(0), _quadratic_roots(w2, _BUTTERWORTH_Q), w2 * w2),
    ]
    if math.isfinite(par.f4):
        w4 = 2 * math.pi * par.f4
        poles = _quadratic_roots(w4, par.q4)
        if math.isfinite(par.f3):
            w3 = 2 * math.pi * par.f3
            sections.append((np.array([-w3]), poles, w4 * w4 / w3))
        else:
            sections.append((np.zeros(0), poles, w4 * w4))
    if math.isfinite(par.f5) and math.isfinite(par.f6):
        w5, w6 = 2 * math.pi * par.f5, 2 * math.pi * par.f6
        # (w5/w6)^2 of the standard's form cancels against the monic normalisation.
        sections.append((_quadratic_roots(w5, par.q5), _quadratic_roots(w6, par.q6), 1.0))
    return sections


def analog_zpk(name: str) -> Zpk:
    """Overall analogue H(s) of a weighting as one zpk triple (rad/s).

    Useful for state-space augmentation; the per-section form is better conditioned.
    """
    sections = analog_sections(name)
    zeros = np.concatenate([z for z, _, _ in sections])
    poles = np.concatenate([p for _, p, _ in sections])
    gain = math.prod(k for _, _, k in sections)
    return zeros, poles, gain


def weighting_response(name: str, freq_hz: ArrayLike) -> np.ndarray:
    """Exact analogue frequency response H(j 2 pi f) of a weighting.

    Parameters
    ----------
    name : str
        Weighting name (case-insensitive).
    freq_hz : array_like
        Frequencies in Hz (any shape, >= 0).

    Returns
    -------
    ndarray of complex
        H at each frequency, same shape as ``freq_hz``.
    """
    freq = np.asarray(freq_hz, dtype=float)
    omega = 2 * math.pi * np.atleast_1d(freq).ravel()
    response = np.ones(omega.shape, dtype=complex)
    for zeros, poles, gain in analog_sections(name):
        response *= signal.freqs_zpk(zeros, poles, gain, worN=omega)[1]
    return response.reshape(freq.shape)


def _check_sample_rate(name: str, fs: float) -> float:
    fs = float(fs)
    if not math.isfinite(fs) or fs <= 0.0:
        raise ComfortError(f'sample rate fs = {fs} Hz; expected a finite value > 0')
    minimum = minimum_sample_rate(name)
    if fs < minimum:
        raise ComfortError(
            f'sample rate fs = {fs:g} Hz is below the {minimum:g} Hz minimum for the bilinear '
            f'{canonical_name(name)} weighting (ISO 8041-1 Table 5 tolerance); upsample first '
            '(scipy.signal.resample_poly) or use weighted_rms_from_spectrum')
    return fs


@lru_cache(maxsize=64)
def _cached_sos(name: str, fs: float) -> np.ndarray:
    rows = []
    for zeros, poles, gain in analog_sections(name):
        digital = signal.bilinear_zpk(zeros, poles, gain, fs)
        rows.append(signal.zpk2sos(*digital))
    sos = np.vstack(rows)
    sos.setflags(write=False)
    return sos


def weighting_sos(name: str, fs: float) -> np.ndarray:
    """Digital weighting filter: bilinear transform of each analogue section.

    Parameters
    ----------
    name : str
        Weighting name (case-insensitive).
    fs : float
        Sample rate in Hz, at least :func:`minimum_sample_rate` (500 Hz for Wk, Wd).

    Returns
    -------
    ndarray, shape (n_sections, 6)
        Second-order sections for ``scipy.signal.sosfilt``.

    Raises
    ------
    ComfortError
        If ``fs`` is not positive or below the minimum rate.
    """
    fs = _check_sample_rate(name, fs)
    return _cached_sos(canonical_name(name), fs).copy()




def apply_weighting(name: str, accel: ArrayLike, fs: float, zi: ArrayLike | None = None,
                    axis: int = -1) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Weight an acceleration signal, filtered from rest (ISO 8041-1 Table 8).

    Parameters
    ----------
    name : str
        Weighting name (case-insensitive).
    accel : array_like
        Acceleration in m/s^2, time along ``axis``.
    fs : float
        Sample rate in Hz (see :func:`weighting_sos`).
    zi : array_like, optional
        Filter state from a previous call (shape as ``sosfilt``: (n_sections, ..., 2, ...));
        ``None`` starts from rest.
    axis : int
        Time axis.

    Returns
    -------
    ndarray, or (ndarray, ndarray)
        The weighted signal; with ``zi`` given, also the final state (as ``sosfilt``).
    """
    x = np.asarray(accel, dtype=float)
    if x.ndim == 0:
        raise ComfortError('accel is a scalar; expected an array of samples in time')
    sos = weighting_sos(name, fs)
    if zi is None:
        return signal.sosfilt(sos, x, axis=axis)
    return signal.sosfilt(sos, x, axis=axis, zi=zi)
