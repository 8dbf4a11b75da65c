"""Exact time stepping: matrix exponential with a first-order hold (FOH) on the inputs.

Over a step of length h the inputs are taken linear between samples,
u(t_k + s) = u_k + (u_{k+1} - u_k) s / h, and the state is advanced exactly:

    x_{k+1} = Phi x_k + Gamma0 u_k + Gamma1 (u_{k+1} - u_k),

with [Phi, Gamma0, Gamma1] the first block row of expm([[A h, B h, 0], [0, 0, I],
[0, 0, 0]]). This is exact for piecewise-linear inputs and unconditionally stable
for a stable A whatever h (the ``paper`` preset has real poles near -1e4 1/s).
It is the same discretisation as ``scipy.signal.lsim`` with ``interp=True``
(:mod:`afv_dynamics.model.discretisation`).

Two APIs: :class:`Stepper` advances one sample at a time with any dt (the dynamics
node), :func:`simulate` runs a whole record (batch, with the blocked evaluation of
:mod:`afv_dynamics.model.batch`; :func:`propagate` is the plain reference loop).
"""
from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from afv_dynamics.model.batch import propagate_fast
from afv_dynamics.model.discretisation import FohDiscretisation, discretise_foh
from afv_dynamics.model.statespace import N_INPUTS, VehicleOccupantModel


class Stepper:
    """Advance the model sample by sample with varying dt (FOH between samples).

    ``reset(u0)`` sets the first input sample; each ``step(dt, u)`` advances from the
    previous input sample to ``u`` taken ``dt`` seconds later and returns the outputs
    at the new time. Discretisations are cached per dt (rounded to 1 ns), so a
    constant-rate stream costs one matrix exponential.
    """

    def __init__(self, model: VehicleOccupantModel, x0: np.ndarray | None = None,
                 cache_size: int = 64) -> None:
        self.model = model
        n = model.A.shape[0]
        self.x = np.zeros(n) if x0 is None else np.array(x0, dtype=float)
        if self.x.shape != (n,):
            raise ValueError(f'x0: expected shape ({n},), got {self.x.shape}')
        self.u: np.ndarray | None = None
        self._cache: OrderedDict[int, FohDiscretisation] = OrderedDict()
        self._cache_size = cache_size

    def discretisation(self, dt: float) -> FohDiscretisation:
        key = int(round(dt * 1e9))
        disc = self._cache.get(key)
        if disc is None:
            disc = discretise_foh(self.model.A, self.model.B, key * 1e-9)
            self._cache[key] = disc
            if len(self._cache) > self._cache_size:
                self._cache.popitem(last=False)
        else:
            self._cache.move_to_end(key)
        return disc

    def _check_u(self, u: np.ndarray) -> np.ndarray:
        u = np.asarray(u, dtype=float)
        if u.shape != (N_INPUTS,):
            raise ValueError(f'input: expected {N_INPUTS} values (7 road displacements, '
                             f'7 road velocities), got shape {u.shape}')
        if not np.all(np.isfinite(u)):
            raise ValueError(f'input: expected finite values, got {u.tolist()}')
        return u

    def reset(self, u0: np.ndarray, x0: np.ndarray | None = None) -> np.ndarray:
        """Start (again) at input ``u0``; returns the outputs at that instant."""
        self.u = self._check_u(u0)
        if x0 is not None:
            self.x = np.array(x0, dtype=float)
        return self.output()

    def step(self, dt: float, u: np.ndarray) -> np.ndarray:
        """Advance by ``dt`` seconds to input sample ``u``; returns y at the new time."""
        u = self._check_u(u)
        if self.u is None:
            raise RuntimeError('Stepper.step called before reset(u0)')
        disc = self.discretisation(dt)
        self.x = disc.phi @ self.x + disc.input_now @ self.u + disc.gamma1 @ u
        self.u = u
        return self.output()

    def output(self) -> np.ndarray:
        if self.u is None:
            raise RuntimeError('Stepper.output called before reset(u0)')
        return self.model.C @ self.x + self.model.D @ self.u


@dataclass(frozen=True)
class SimulationResult:
    """Outputs (N, n_out) and states (N, 28) at the sample times t (N,)."""

    t: np.ndarray
    outputs: np.ndarray
    states: np.ndarray
    output_names: tuple[str, ...]

    def output(self, name: str) -> np.ndarray:
        try:
            return self.outputs[:, self.output_names.index(name)]
        except ValueError:
            raise KeyError(f'unknown output {name!r}') from None


def road_inputs(displacement: np.ndarray, velocity: np.ndarray) -> np.ndarray:
    """Stack (N, 7) road displacements and velocities into the (N, 14) input array."""
    displacement = np.asarray(displacement, dtype=float)
    velocity = np.asarray(velocity, dtype=float)
    if displacement.ndim != 2 or displacement.shape[1] != 7 or velocity.shape != displacement.shape:
        raise ValueError('road inputs: expected displacement and velocity arrays of shape (N, 7), '
                         f'got {displacement.shape} and {velocity.shape}')
    return np.hstack([displacement, velocity])


def propagate(disc: FohDiscretisation, u: np.ndarray, x0: np.ndarray) -> np.ndarray:
    """States (N, n) for inputs u (N, m) sampled every disc.dt (reference recursion)."""
    forcing = u[:-1] @ disc.input_now.T + u[1:] @ disc.gamma1.T
    x = np.empty((u.shape[0], x0.shape[0]))
    x[0] = x0
    phi_t = disc.phi.T
    for k in range(u.shape[0] - 1):
        x[k + 1] = x[k] @ phi_t + forcing[k]
    return x


def simulate(model: VehicleOccupantModel, t: np.ndarray, road_displacement: np.ndarray,
             road_velocity: np.ndarray, x0: np.ndarray | None = None) -> SimulationResult:
    """Batch run on uniformly sampled road inputs (N, 7) each, from rest unless x0."""
    t = np.asarray(t, dtype=float)
    u = road_inputs(road_displacement, road_velocity)
    if t.ndim != 1 or t.shape[0] != u.shape[0] or t.shape[0] < 2:
        raise ValueError(f't: expected {u.shape[0]} (>= 2) sample times, got shape {t.shape}')
    steps = np.diff(t)
    dt = float(steps.mean())
    if not np.allclose(steps, dt, rtol=1e-9, atol=1e-12):
        raise ValueError('t: expected uniform sampling for the batch API; use Stepper for '
                         f'varying steps (steps range {steps.min()}..{steps.max()} s)')
    x0 = np.zeros(model.A.shape[0]) if x0 is None else np.asarray(x0, dtype=float)
    states = propagate_fast(discretise_foh(model.A, model.B, dt), u, x0)
    outputs = states @ model.C.T + u @ model.D.T
    return SimulationResult(t=t, outputs=outputs, states=states, output_names=model.output_names)
