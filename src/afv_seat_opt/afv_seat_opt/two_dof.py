"""The 2-dof occupant-seat model of the seed paper's Fig. 2 (plain numpy/scipy).

Occupant (sprung) mass ``ms`` sits on the thigh/pelvis element ``Ks``, ``Cs`` on the
seat (unsprung) mass ``mt``, which sits on the seat suspension spring ``Kt`` driven by a
base displacement ``Xr``::

    ms Xs'' = -Ks (Xs - Xt) - Cs (Xs' - Xt')
    mt Xt'' =  Ks (Xs - Xt) + Cs (Xs' - Xt') - Kt (Xt - Xr) - Ct (Xt' - Xr')

``Ct`` (the seat damper Cp of the 14-dof model) is *not* in the paper's Fig. 2 model
(ERRATA 11); it defaults to 0 and is offered as an option. Physically (ERRATA 11) Ks, Cs are
the cushion/thigh values Kth, Cth of Table 1 and Kt is the seat suspension Kp; ``ms`` is the
occupant's total mass and ``mt`` the seat mass mp.

The base ``Xr`` is either the paper's track profile applied directly (what the paper did,
ERRATA 11; :func:`paper_track_base`, :func:`afv_seat_opt.floor_base.track_base`) or the
chassis floor motion under the seat computed with the 14-dof model
(:func:`afv_seat_opt.floor_base.floor_base`).
SI units throughout (m, s, kg, N/m, N s/m).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike
from scipy import signal

from afv_seat_opt.errors import SeatOptError, check_nonnegative, check_positive
from afv_seat_opt.paper import (
    PAPER_NOMINAL,
    PAPER_TRACK_AMPLITUDE,
    PAPER_TRACK_CYCLES,
    PAPER_TRACK_SPEED_KMH,
    PAPER_TRACK_WAVELENGTH,
)
from afv_seat_opt.settings import InvariantRunSettings, default_of
from afv_terrain.profiles import CosineBumps

if TYPE_CHECKING:  # annotations only: the 2-dof model needs nothing of the 14-dof one
    from afv_dynamics.model.params import ModelParams

__all__ = ['PAPER_NOMINAL', 'PAPER_TRACK_AMPLITUDE', 'PAPER_TRACK_CYCLES',
           'PAPER_TRACK_SPEED_KMH', 'PAPER_TRACK_WAVELENGTH', 'OUTPUTS', 'SeatModel2Dof',
           'paper_track_profile', 'paper_track_base', 'paper_track_duration',
           'paper_track_response', 'SETTLE_S', 'RATE_HZ']

#: How long (s) a run on a road that ends (the paper track) goes on after the crossing.
SETTLE_S = 3.0
#: Sample rate (Hz) of the 2-dof runs: the request's default.
RATE_HZ = default_of(InvariantRunSettings, 'sample_rate_hz')

OUTPUTS = ('occupant.displacement', 'seat.displacement', 'occupant.acceleration',
           'seat.acceleration', 'cushion.deflection', 'seat_travel.displacement')


@dataclass(frozen=True)
class SeatModel2Dof:
    """Fig. 2 occupant-seat model; paper symbols in brackets.

    occupant_mass (ms, kg), seat_mass (mt, kg), cushion_stiffness (Ks, N/m),
    cushion_damping (Cs, N s/m), seat_stiffness (Kt, N/m), seat_damping (Ct, N s/m,
    0 as in the paper).
    """

    occupant_mass: float
    seat_mass: float
    cushion_stiffness: float
    cushion_damping: float
    seat_stiffness: float
    seat_damping: float = 0.0

    def __post_init__(self) -> None:
        for name in ('occupant_mass', 'seat_mass', 'cushion_stiffness', 'seat_stiffness'):
            object.__setattr__(self, name, check_positive(getattr(self, name), name))
        for name in ('cushion_damping', 'seat_damping'):
            object.__setattr__(self, name, check_nonnegative(getattr(self, name), name))

    # -- construction -----------------------------------------------------------------
    @classmethod
    def from_symbols(cls, ms: float, mt: float, Cs: float, Ks: float, Kt: float,
                     Ct: float = 0.0) -> SeatModel2Dof:
        return cls(ms, mt, Ks, Cs, Kt, Ct)

    @classmethod
    def paper_nominal(cls) -> SeatModel2Dof:
        return cls.from_symbols(**PAPER_NOMINAL)

    @classmethod
    def from_composite(cls, params: ModelParams,
                       include_seat_damping: bool = False) -> SeatModel2Dof:
        """The 2-dof reduction of a 14-dof :class:`~afv_dynamics.model.params.ModelParams`.

        ms = total occupant mass, mt = seat mass mp, Ks, Cs = Kth, Cth, Kt = Kp and,
        only if ``include_seat_damping``, Ct = Cp (the paper drops it, ERRATA 11).
        """
        o, v = params.occupant, params.vehicle
        return cls(o.total_mass, v.seat_mass, o.thigh_seat.stiffness, o.thigh_seat.damping,
                   v.seat.stiffness, v.seat.damping if include_seat_damping else 0.0)

    def replace(self, **changes: float) -> SeatModel2Dof:
        return dataclasses.replace(self, **changes)

    # -- matrices ----------------------------------------------------------------------
    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Mass, damping and stiffness matrices for q = (Xs, Xt)."""
        ms, mt = self.occupant_mass, self.seat_mass
        ks, cs = self.cushion_stiffness, self.cushion_damping
        kt, ct = self.seat_stiffness, self.seat_damping
        m = np.diag([ms, mt])
        c = np.array([[cs, -cs], [-cs, cs + ct]])
        k = np.array([[ks, -ks], [-ks, ks + kt]])
        return m, c, k

    def state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(A, B, C, D) with x = (Xs, Xt, Xs', Xt'), u = (Xr, Xr'), outputs :data:`OUTPUTS`."""
        m, c, k = self.matrices()
        minv = np.diag(1.0 / np.diag(m))
        f_disp = np.array([[0.0], [self.seat_stiffness]])
        f_vel = np.array([[0.0], [self.seat_damping]])
        a = np.block([[np.zeros((2, 2)), np.eye(2)], [-minv @ k, -minv @ c]])
        b = np.block([[np.zeros((2, 2))], [minv @ f_disp, minv @ f_vel]])
        acc_rows = a[2:], b[2:]
        cmat = np.vstack([[1, 0, 0, 0], [0, 1, 0, 0], acc_rows[0],
                          [1, -1, 0, 0], [0, 1, 0, 0]]).astype(float)
        dmat = np.vstack([[0, 0], [0, 0], acc_rows[1], [0, 0], [-1, 0]]).astype(float)
        return a, b, cmat, dmat

    # -- frequency domain --------------------------------------------------------------
    def frequency_response(self, freq_hz: ArrayLike) -> dict[str, np.ndarray]:
        """Complex response per unit base displacement Xr at ``freq_hz`` (Hz), each output.

        The base velocity is consistent (j w Xr). Accelerations are in (m/s^2)/m.
        """
        f = np.asarray(freq_hz, dtype=float)
        s = 2j * np.pi * f
        m, c, k = self.matrices()
        force = np.stack([np.zeros_like(s), self.seat_stiffness + self.seat_damping * s])
        # Solve (M s^2 + C s + K) q = F for every frequency (2x2, by Cramer's rule).
        z = m[None] * (s ** 2)[:, None, None] + c[None] * s[:, None, None] + k[None]
        det = z[:, 0, 0] * z[:, 1, 1] - z[:, 0, 1] * z[:, 1, 0]
        xs = (-z[:, 0, 1] * force[1]) / det
        xt = (z[:, 0, 0] * force[1]) / det
        return {'occupant.displacement': xs, 'seat.displacement': xt,
                'occupant.acceleration': s ** 2 * xs, 'seat.acceleration': s ** 2 * xt,
                'cushion.deflection': xs - xt, 'seat_travel.displacement': xt - 1.0}

    def transmissibility(self, freq_hz: ArrayLike, body: str = 'occupant') -> np.ndarray:
        """|X/Xr| of ``body`` ('occupant' = Xs, 'seat' = Xt) for base displacement."""
        if body not in ('occupant', 'seat'):
            raise SeatOptError(f"body: expected 'occupant' or 'seat', got {body!r}")
        return np.abs(self.frequency_response(freq_hz)[f'{body}.displacement'])

    # -- time domain -------------------------------------------------------------------
    def simulate(self, t: ArrayLike, base_displacement: ArrayLike,
                 base_velocity: ArrayLike | None = None) -> dict[str, np.ndarray]:
        """Response from rest to a sampled base motion (exact for piecewise-linear input).

        ``base_velocity`` defaults to the numerical derivative of the displacement; it only
        matters when ``seat_damping`` > 0.
        """
        t = np.asarray(t, dtype=float)
        xr = np.asarray(base_displacement, dtype=float)
        if t.ndim != 1 or t.size < 2 or np.any(np.diff(t) <= 0):
            raise SeatOptError('t: expected an increasing 1-D array of at least 2 samples')
        if xr.shape != t.shape:
            raise SeatOptError(f'base_displacement: expected shape {t.shape}, got {xr.shape}')
        vr = np.gradient(xr, t) if base_velocity is None else np.asarray(base_velocity, float)
        if vr.shape != t.shape:
            raise SeatOptError(f'base_velocity: expected shape {t.shape}, got {vr.shape}')
        a, b, c, d = self.state_space()
        _, y, _ = signal.lsim((a, b, c, d), np.column_stack([xr, vr]), t)
        y = np.atleast_2d(y)
        out = {name: y[:, i] for i, name in enumerate(OUTPUTS)}
        out['t'] = t
        out['base.displacement'] = xr
        return out


def paper_track_profile(x: ArrayLike, amplitude: float = PAPER_TRACK_AMPLITUDE,
                        wavelength: float = PAPER_TRACK_WAVELENGTH,
                        cycles: int = PAPER_TRACK_CYCLES) -> tuple[np.ndarray, np.ndarray]:
    """(z, dz/dx) of the paper's track: A'/2 (1 - cos(2 pi x / lambda)) for 0 <= x <= n lambda.

    0..A' swing (ERRATA 5: the (1 - cos) form, 0.15 m peak to peak for A' = 0.15 m). The
    profile is the terrain package's, so the 2-dof and 14-dof runs see the same ground.
    """
    track = CosineBumps(check_positive(amplitude, 'amplitude'),
                        check_positive(wavelength, 'wavelength'), cycles=cycles)
    x = np.asarray(x, dtype=float)
    return track.elevation(x), track.slope(x)


def paper_track_base(t: ArrayLike, speed_kmh: float = PAPER_TRACK_SPEED_KMH, delay: float = 0.0,
                     amplitude: float = PAPER_TRACK_AMPLITUDE,
                     wavelength: float = PAPER_TRACK_WAVELENGTH,
                     cycles: int = PAPER_TRACK_CYCLES) -> tuple[np.ndarray, np.ndarray]:
    """Base displacement and velocity of one point crossing the paper's track at ``speed_kmh``,
    reaching its start at time ``delay`` (s).
    """
    speed = check_positive(speed_kmh, 'speed_kmh') / 3.6
    z, dz = paper_track_profile(speed * (np.asarray(t, float) - delay), amplitude, wavelength,
                                cycles)
    return z, dz * speed


def paper_track_duration(speed_kmh: float = PAPER_TRACK_SPEED_KMH, settle: float = SETTLE_S,
                         extra_length: float = 0.0) -> float:
    """Time (s) to cross the track (plus ``extra_length`` m, e.g. the wheelbase) and settle."""
    speed = check_positive(speed_kmh, 'speed_kmh') / 3.6
    return (PAPER_TRACK_CYCLES * PAPER_TRACK_WAVELENGTH + extra_length) / speed + settle


def paper_track_response(model: SeatModel2Dof, speed_kmh: float = PAPER_TRACK_SPEED_KMH,
                         fs: float = RATE_HZ, settle: float = SETTLE_S) -> dict[str, np.ndarray]:
    """The 2-dof response with the paper's track applied directly as the base (ERRATA 11)."""
    fs = check_positive(fs, 'fs')
    t = np.arange(0.0, paper_track_duration(speed_kmh, settle), 1.0 / fs)
    xr, vr = paper_track_base(t, speed_kmh)
    return model.simulate(t, xr, vr)
