"""Modal analysis: natural frequency, damping ratio and dominant dof of every mode.

Damped modes come from the eigenvalues of A: an oscillatory pair lambda, conj(lambda)
gives f_n = |lambda| / 2 pi and zeta = -Re(lambda) / |lambda|; a real eigenvalue (an
overdamped motion, as the ``paper`` preset's chassis has) is listed on its own with
zeta = 1 and f_n = |lambda| / 2 pi, its corner frequency. Undamped modes come from
K v = w^2 M v. The dominant dof is the one with the largest share of the mode's
kinetic energy 1/2 m_j |v_j|^2 (I_y for pitch).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from scipy.linalg import eig, eigh

from afv_dynamics.model.assembly import DOF_NAMES
from afv_dynamics.model.statespace import VehicleOccupantModel


@dataclass(frozen=True)
class Mode:
    frequency_hz: float
    damping_ratio: float
    dominant_dof: str
    energy_share: float     # share of kinetic energy in the dominant dof (0..1)
    kind: str               # 'oscillatory', 'real' or 'undamped'
    eigenvalue_real: float
    eigenvalue_imag: float

    def to_dict(self) -> dict:
        return asdict(self)


def _dominant(masses: np.ndarray, velocity_shape: np.ndarray) -> tuple[str, float]:
    energy = masses * np.abs(velocity_shape) ** 2
    total = energy.sum()
    j = int(np.argmax(energy))
    return DOF_NAMES[j], float(energy[j] / total) if total > 0 else 0.0


def damped_modes(model: VehicleOccupantModel, imag_tol: float = 1e-9) -> list[Mode]:
    """Modes of A, sorted by frequency."""
    masses = np.diag(model.mechanics.mass)
    values, vectors = eig(model.A)
    modes = []
    for lam, vec in zip(values, vectors.T, strict=True):
        if lam.imag < -imag_tol * max(1.0, abs(lam)):
            continue  # the conjugate of a pair already listed
        real = abs(lam.imag) <= imag_tol * max(1.0, abs(lam))
        # For a state eigenvector the velocities are lambda times the displacements.
        dof, share = _dominant(masses, vec[1::2])
        magnitude = abs(lam)
        modes.append(Mode(
            frequency_hz=float(magnitude / (2 * np.pi)),
            damping_ratio=1.0 if real else float(-lam.real / magnitude),
            dominant_dof=dof, energy_share=share, kind='real' if real else 'oscillatory',
            eigenvalue_real=float(lam.real), eigenvalue_imag=0.0 if real else float(lam.imag)))
    return sorted(modes, key=lambda m: m.frequency_hz)


def undamped_modes(model: VehicleOccupantModel) -> list[Mode]:
    """Modes of K v = w^2 M v (damping ignored), sorted by frequency."""
    m, k = model.mechanics.mass, model.mechanics.stiffness
    w2, vectors = eigh(k, m)
    masses = np.diag(m)
    modes = []
    for value, vec in zip(w2, vectors.T, strict=True):
        dof, share = _dominant(masses, vec)
        omega = float(np.sqrt(max(value, 0.0)))
        modes.append(Mode(frequency_hz=omega / (2 * np.pi), damping_ratio=0.0, dominant_dof=dof,
                          energy_share=share, kind='undamped', eigenvalue_real=0.0,
                          eigenvalue_imag=omega))
    return modes
