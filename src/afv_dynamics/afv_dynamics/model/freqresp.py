"""Frequency response of the model to road inputs at the seven wheel stations.

For wheel i the road displacement a_i and its velocity s a_i enter together, so the
transfer function from a_i to output y is

    H_i(s) = C (sI - A)^-1 (B[:, i] + s B[:, 7+i]) + D[:, i] + s D[:, 7+i].

The paper's Figs 6-7 show |H| in dB for the head and the chassis bounce (its
notation z13 = state 1 from wheel 3).

:class:`FrequencyResponse` precomputes, once per model, what every frequency grid needs,
so that many grids (one per vehicle speed in a ride-limit scan or a sweep) cost one small
matrix product each. Since (sI - A)^-1 s B_v = B_v + (sI - A)^-1 A B_v,

    H(s) = (C B_v + D_d) + s D_v + C (sI - A)^-1 (B_d + A B_v),

and with the eigendecomposition A = V diag(lambda) V^-1 the last term is the modal sum
sum_k R_k / (s - lambda_k), R_k = (C V)[:, k] (V^-1 (B_d + A B_v))[k, :]: one
(n_freq x 28) by (28 x n_out n_in) product for the whole grid.

Accuracy guard. A modal sum is only as good as the eigenvector basis: its rounding error
grows with cond(V) (the model has repeated eigenvalues from its identical wheel stations,
and the ``paper`` preset a nearly coincident pair of slow real poles). The decomposition
is used only when cond(V) <= ``max_condition`` *and* it reproduces the direct solve, on a
check grid through every pole's frequency (0, |lambda_k| / 2 pi, |Im lambda_k| / 2 pi and
a log grid two decades either side), within ``tolerance`` of each response's peak on that
grid; otherwise every grid is solved directly, batched (``numpy.linalg.solve`` on a
stacked (F, 28, 28) array). ``method``, ``eigenvector_condition``, ``check_error`` and
``reason`` say which was taken and why.

Error measure: for each response (one output, one wheel), max_f |H - H_direct| over its
peak max_f |H_direct|. Element by element relative error is not a meaningful target: near
the antiresonances and in the high-frequency tails (|H| down by 1e5..1e10) two direct
solves of the same system (the 28-state and the 14-dof second-order form) already differ
by up to ~1e-6 relative.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from afv_dynamics.model.params import N_WHEELS
from afv_dynamics.model.statespace import VehicleOccupantModel

#: Largest cond(V) (2-norm) of the eigenvector matrix for the modal evaluation: beyond it
#: eps cond(V) alone is ~2e-10, too close to the accuracy the modal path promises.
MAX_EIGENVECTOR_CONDITION = 1.0e6
#: Largest error of the modal evaluation on the check grid, relative to each response's
#: peak (both presets: ~1e-10 paper, ~2e-12 plausible).
CHECK_TOLERANCE = 1.0e-9
#: Frequencies per batched direct solve (bounds the (chunk, n, n) complex work array).
DIRECT_CHUNK = 512
#: wheel_frequency_response solves grids of at most this many frequencies directly.
DIRECT_BELOW = 64
METHODS = ('auto', 'modal', 'direct')


def _frequencies(freq_hz: ArrayLike) -> np.ndarray:
    freq = np.atleast_1d(np.asarray(freq_hz, dtype=float))
    if freq.ndim != 1 or not np.all(np.isfinite(freq)) or np.any(freq < 0):
        raise ValueError('freq_hz: expected a 1-D array of finite, non-negative frequencies '
                         '(Hz)')
    return freq


def relative_error(h: np.ndarray, reference: np.ndarray) -> float:
    """Max over responses of max_f |h - reference| / max_f |reference| (axis 0 = frequency).

    A response that is zero at every frequency counts its absolute error.
    """
    diff = np.abs(np.asarray(h) - np.asarray(reference)).max(axis=0)
    peak = np.abs(np.asarray(reference)).max(axis=0)
    with np.errstate(divide='ignore', invalid='ignore'):
        ratio = np.where(peak > 0, diff / np.where(peak > 0, peak, 1.0), diff)
    return float(np.max(ratio)) if ratio.size else 0.0


class FrequencyResponse:
    """H(f) (F, n_out, n_in) of x' = A x + B_d u + B_v u', y = C x + D_d u + D_v u'.

    Precomputed once (eigendecomposition, check); each call evaluates one frequency grid.
    ``method``: 'auto' (modal when it passes the guard, else direct), 'modal' (forced, for
    tests and benchmarks) or 'direct'.
    """

    def __init__(self, a: ArrayLike, b_disp: ArrayLike, b_vel: ArrayLike, c: ArrayLike,
                 d_disp: ArrayLike, d_vel: ArrayLike, *, method: str = 'auto',
                 max_condition: float = MAX_EIGENVECTOR_CONDITION,
                 tolerance: float = CHECK_TOLERANCE,
                 output_names: tuple[str, ...] | None = None) -> None:
        if method not in METHODS:
            raise ValueError(f'method: expected one of {", ".join(METHODS)}, got {method!r}')
        self.a = np.asarray(a, dtype=float)
        n = self.a.shape[0]
        if self.a.shape != (n, n):
            raise ValueError(f'A: expected a square matrix, got shape {self.a.shape}')
        self.b_disp, self.b_vel = (np.asarray(b, dtype=float).reshape(n, -1)
                                   for b in (b_disp, b_vel))
        self.c = np.atleast_2d(np.asarray(c, dtype=float))
        p, m = self.c.shape[0], self.b_disp.shape[1]
        self.d_disp, self.d_vel = (np.asarray(d, dtype=float).reshape(p, m)
                                   for d in (d_disp, d_vel))
        if self.b_vel.shape != (n, m) or self.c.shape != (p, n):
            raise ValueError(f'B_v, C: expected shapes ({n}, {m}) and ({p}, {n}), got '
                             f'{self.b_vel.shape} and {self.c.shape}')
        self.output_names = output_names
        self.shape = (p, m)
        # Frequency-independent part C B_v + D_d and the slope D_v of the direct term.
        self._constant = self.c @ self.b_vel + self.d_disp
        self._shifted_b = self.b_disp + self.a @ self.b_vel       # B_d + A B_v
        self.eigenvector_condition = float('nan')
        self.check_error: float | None = None
        self.method = 'direct'
        self.reason = 'direct solve requested' if method == 'direct' else ''
        if method != 'direct':
            self._decompose(method, max_condition, tolerance)

    @classmethod
    def of_model(cls, model: VehicleOccupantModel,
                 outputs: list[str] | tuple[str, ...] | None = None,
                 **options) -> FrequencyResponse:
        """Per unit road displacement at each of the 7 wheels, its road velocity included."""
        rows = model.output_indices(outputs)
        d = model.D[rows]
        return cls(model.A, model.B[:, :N_WHEELS], model.B[:, N_WHEELS:], model.C[rows],
                   d[:, :N_WHEELS], d[:, N_WHEELS:],
                   output_names=tuple(model.output_names[r] for r in rows), **options)

    # -- set-up ------------------------------------------------------------------------
    def _decompose(self, method: str, max_condition: float, tolerance: float) -> None:
        eigenvalues, vectors = np.linalg.eig(self.a)
        condition = float(np.linalg.cond(vectors))
        self.eigenvector_condition = condition
        if method == 'auto' and not condition <= max_condition:
            self.reason = (f'eigenvector matrix ill-conditioned: cond(V) = {condition:.3g} > '
                           f'{max_condition:.3g}')
            return
        try:
            modal_b = np.linalg.solve(vectors, self._shifted_b)       # V^-1 (B_d + A B_v)
        except np.linalg.LinAlgError:
            self.reason = 'eigenvector matrix singular'
            return
        p, m = self.shape
        cv = self.c @ vectors
        self._eigenvalues = eigenvalues
        self._residues = np.ascontiguousarray(
            (cv.T[:, :, None] * modal_b[:, None, :]).reshape(eigenvalues.size, p * m))
        check = self.check_frequencies(eigenvalues)
        self.check_error = relative_error(self._modal(check), self.direct(check))
        if method == 'auto' and not self.check_error <= tolerance:
            self.reason = (f'modal evaluation off the direct solve by {self.check_error:.3g} '
                           f'(> {tolerance:.3g}) of the peak on the check grid')
            return
        self.method = 'modal'
        self.reason = (f'modal: cond(V) = {condition:.3g}, check error {self.check_error:.3g}'
                       if method == 'auto' else 'modal evaluation requested')

    @staticmethod
    def check_frequencies(eigenvalues: np.ndarray, points: int = 64) -> np.ndarray:
        """Frequencies (Hz) where a modal sum is least accurate.

        0, every pole's |lambda| and |Im lambda| over 2 pi, and a log grid two decades
        either side of them.
        """
        magnitude = np.abs(eigenvalues)
        poles = np.concatenate([magnitude, np.abs(eigenvalues.imag)]) / (2 * np.pi)
        poles = poles[poles > 0]
        if poles.size == 0:
            return np.array([0.0, 1.0])
        grid = np.geomspace(poles.min() / 100.0, poles.max() * 100.0, points)
        return np.unique(np.concatenate([[0.0], poles, grid]))

    # -- evaluation --------------------------------------------------------------------
    def __call__(self, freq_hz) -> np.ndarray:
        """Complex H (F, n_out, n_in) at ``freq_hz`` (Hz)."""
        freq = _frequencies(freq_hz)
        return self._modal(freq) if self.method == 'modal' else self.direct(freq)

    def _modal(self, freq: np.ndarray) -> np.ndarray:
        s = 2j * np.pi * freq
        resolvent = 1.0 / (s[:, None] - self._eigenvalues[None, :])
        h = (resolvent @ self._residues).reshape(freq.size, *self.shape)
        h += self._constant
        if np.any(self.d_vel):
            h += s[:, None, None] * self.d_vel
        return h

    def direct(self, freq_hz: ArrayLike) -> np.ndarray:
        """The same H by one LU solve per frequency, batched (reference and fallback)."""
        freq = _frequencies(freq_hz)
        n = self.a.shape[0]
        out = np.empty((freq.size, *self.shape), dtype=complex)
        eye = np.eye(n)
        for start in range(0, freq.size, DIRECT_CHUNK):
            s = 2j * np.pi * freq[start:start + DIRECT_CHUNK]
            matrices = s[:, None, None] * eye - self.a
            x = np.linalg.solve(matrices, self.b_disp + s[:, None, None] * self.b_vel)
            out[start:start + s.size] = (self.c @ x + self.d_disp
                                         + s[:, None, None] * self.d_vel)
        return out

    def road(self, freq_hz: ArrayLike, lags_s: ArrayLike) -> np.ndarray:
        """H (F, n_out) to one road met by input i ``lags_s[i]`` later (full coherence)."""
        freq = _frequencies(freq_hz)
        lags = np.asarray(lags_s, dtype=float)
        if lags.shape != (self.shape[1],):
            raise ValueError(f'lags_s: expected {self.shape[1]} lags (s), got shape '
                             f'{lags.shape}')
        delay = np.exp(-2j * np.pi * freq[:, None] * lags[None, :])
        return np.einsum('fow,fw->fo', self(freq), delay)

    def describe(self) -> dict:
        return {'method': self.method, 'reason': self.reason,
                'eigenvector_condition': self.eigenvector_condition,
                'check_error': self.check_error}


def wheel_frequency_response(model: VehicleOccupantModel, freq_hz: np.ndarray,
                             outputs: list[str] | tuple[str, ...] | None = None) -> np.ndarray:
    """Complex H (n_freq, n_out, 7) per unit road displacement at each wheel.

    Builds a :class:`FrequencyResponse` (keep one to evaluate many grids of one model); a
    short grid is solved directly (the decomposition's check alone costs ~100 solves).
    """
    freq = _frequencies(freq_hz)
    method = 'direct' if freq.size <= DIRECT_BELOW else 'auto'
    return FrequencyResponse.of_model(model, outputs, method=method)(freq)


def road_frequency_response(model: VehicleOccupantModel, freq_hz: np.ndarray,
                            lags_s: np.ndarray,
                            outputs: list[str] | tuple[str, ...] | None = None) -> np.ndarray:
    """Complex H (n_freq, n_out) to one road profile met by wheel i ``lags_s[i]`` later."""
    freq = _frequencies(freq_hz)
    method = 'direct' if freq.size <= DIRECT_BELOW else 'auto'
    return FrequencyResponse.of_model(model, outputs, method=method).road(freq, lags_s)


def magnitude_db(h: np.ndarray) -> np.ndarray:
    """20 log10 |H| (dB); -inf where H is exactly zero."""
    with np.errstate(divide='ignore'):
        return 20.0 * np.log10(np.abs(h))


def phase_deg(h: np.ndarray, axis: int = 0) -> np.ndarray:
    """Unwrapped phase in degrees along the frequency axis."""
    return np.degrees(np.unwrap(np.angle(h), axis=axis))
