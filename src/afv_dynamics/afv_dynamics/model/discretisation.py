"""The exact first-order-hold discretisation of (A, B): Phi, Gamma0, Gamma1 of one step.

Its own module so that :mod:`.stepper` (the one-sample stepper) and :mod:`.batch` (the
blocked evaluation) both import it and not each other.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm


@dataclass(frozen=True)
class FohDiscretisation:
    """Phi, Gamma0, Gamma1 of one step length ``dt`` (s)."""

    dt: float
    phi: np.ndarray
    gamma0: np.ndarray
    gamma1: np.ndarray

    @property
    def input_now(self) -> np.ndarray:
        """Weight of u_k in x_{k+1} (Gamma0 - Gamma1)."""
        return self.gamma0 - self.gamma1


def discretise_foh(a: np.ndarray, b: np.ndarray, dt: float) -> FohDiscretisation:
    """Exact FOH discretisation of (A, B) for step ``dt`` (s)."""
    if not (np.isfinite(dt) and dt > 0.0):
        raise ValueError(f'dt: expected a positive finite step in seconds, got {dt!r}')
    n, m = b.shape
    block = np.zeros((n + 2 * m, n + 2 * m))
    block[:n, :n] = a * dt
    block[:n, n:n + m] = b * dt
    block[n:n + m, n + m:] = np.eye(m)
    e = expm(block)
    return FohDiscretisation(dt=float(dt), phi=e[:n, :n], gamma0=e[:n, n:n + m],
                             gamma1=e[:n, n + m:])
