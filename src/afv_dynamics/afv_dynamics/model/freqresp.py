"""Frequency response of the model to road inputs at the seven wheel stations.

For wheel i the road displacement a_i and its velocity s a_i enter together, so the
transfer function from a_i to output y is

    H_i(s) = C (sI - A)^-1 (B[:, i] + s B[:, 7+i]) + D[:, i] + s D[:, 7+i].

The paper's Figs 6-7 show |H| in dB for the head and the chassis bounce (its
notation z13 = state 1 from wheel 3).
"""
from __future__ import annotations

import numpy as np

from afv_dynamics.model.params import N_WHEELS
from afv_dynamics.model.statespace import VehicleOccupantModel


def wheel_frequency_response(model: VehicleOccupantModel, freq_hz: np.ndarray,
                             outputs: list[str] | tuple[str, ...] | None = None) -> np.ndarray:
    """Complex H (n_freq, n_out, 7) per unit road displacement at each wheel."""
    freq_hz = np.atleast_1d(np.asarray(freq_hz, dtype=float))
    if not np.all(np.isfinite(freq_hz)) or np.any(freq_hz < 0):
        raise ValueError('freq_hz: expected finite, non-negative frequencies')
    rows = model.output_indices(outputs)
    c, d = model.C[rows], model.D[rows]
    b_disp, b_vel = model.B[:, :N_WHEELS], model.B[:, N_WHEELS:]
    d_disp, d_vel = d[:, :N_WHEELS], d[:, N_WHEELS:]
    n = model.A.shape[0]
    eye = np.eye(n)
    out = np.empty((freq_hz.size, len(rows), N_WHEELS), dtype=complex)
    for k, f in enumerate(freq_hz):
        s = 2j * np.pi * f
        x = np.linalg.solve(s * eye - model.A, b_disp + s * b_vel)
        out[k] = c @ x + d_disp + s * d_vel
    return out


def road_frequency_response(model: VehicleOccupantModel, freq_hz: np.ndarray,
                            lags_s: np.ndarray,
                            outputs: list[str] | tuple[str, ...] | None = None) -> np.ndarray:
    """Complex H (n_freq, n_out) to one road profile met by wheel i ``lags_s[i]`` later."""
    h = wheel_frequency_response(model, freq_hz, outputs)
    freq_hz = np.atleast_1d(np.asarray(freq_hz, dtype=float))
    delay = np.exp(-2j * np.pi * freq_hz[:, None] * np.asarray(lags_s, dtype=float)[None, :])
    return np.einsum('fow,fw->fo', h, delay)


def magnitude_db(h: np.ndarray) -> np.ndarray:
    """20 log10 |H| (dB); -inf where H is exactly zero."""
    with np.errstate(divide='ignore'):
        return 20.0 * np.log10(np.abs(h))


def phase_deg(h: np.ndarray, axis: int = 0) -> np.ndarray:
    """Unwrapped phase in degrees along the frequency axis."""
    return np.degrees(np.unwrap(np.angle(h), axis=axis))
