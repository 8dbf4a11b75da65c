"""Assemble M, C, K of the 14-dof vehicle-occupant model from its elements.

Each spring-damper joins two *points*; a point is a linear combination of the
degrees of freedom (a chassis point at signed distance x moves by Y + x*theta) or
a road input. The element's potential energy is 1/2 k (d . q - u)^2 with d the
difference of its two points, so it adds k d d^T to K (and c d d^T to C) and, when
one end is on the road, k d a_i + c d da_i/dt to the generalised force. Assembling
from elements, rather than typing the rows of the printed system matrix, avoids the
sign slips listed in ERRATA 7.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from afv_dynamics.model.params import N_WHEELS, ModelParams, SpringDamper

#: Degrees of freedom in the paper's order (eq 15: X1/X2 = Yh/dYh, ...).
DOF_NAMES: tuple[str, ...] = (
    'head', 'upper_torso', 'lower_torso', 'thigh_pelvis', 'seat',
    'chassis_bounce', 'chassis_pitch') + tuple(f'wheel_{i}' for i in range(1, N_WHEELS + 1))
N_DOF = len(DOF_NAMES)
HEAD, UPPER_TORSO, LOWER_TORSO, THIGH_PELVIS, SEAT, BOUNCE, PITCH = range(7)
WHEEL0 = 7


@dataclass(frozen=True)
class Element:
    """A spring-damper between point ``a`` and point ``b`` (or the road input ``road``).

    ``a`` and ``b`` are dof-weight vectors (length N_DOF); ``road`` is the wheel
    index whose road displacement is the far end, or None.
    """

    name: str
    a: np.ndarray
    b: np.ndarray
    stiffness: float
    damping: float
    road: int | None = None

    @property
    def direction(self) -> np.ndarray:
        return self.a - self.b


@dataclass(frozen=True)
class MechanicalSystem:
    """Second-order model M q'' + C q' + K q = Kr a + Cr a' (a: road displacements)."""

    mass: np.ndarray           # M (N_DOF, N_DOF)
    damping: np.ndarray        # C
    stiffness: np.ndarray      # K
    road_stiffness: np.ndarray  # Kr (N_DOF, 7): force per metre of road displacement
    road_damping: np.ndarray    # Cr (N_DOF, 7): force per m/s of road velocity
    elements: tuple[Element, ...]
    floor_point: np.ndarray     # chassis point under the seat, Y + Xp*theta


def _unit(index: int) -> np.ndarray:
    e = np.zeros(N_DOF)
    e[index] = 1.0
    return e


def chassis_point(x: float) -> np.ndarray:
    """Dof weights of the chassis point at signed distance ``x`` ahead of the c.g."""
    return _unit(BOUNCE) + x * _unit(PITCH)


def build_elements(params: ModelParams) -> tuple[Element, ...]:
    """Every spring-damper of the composite model (paper Fig. 1, eqs 1-14)."""
    o, v = params.occupant, params.vehicle

    def link(name: str, a: np.ndarray, b: np.ndarray, sd: SpringDamper,
             road: int | None = None) -> Element:
        return Element(name, a, b, sd.stiffness, sd.damping, road)

    zero = np.zeros(N_DOF)
    elements = [
        link('head_neck', _unit(HEAD), _unit(UPPER_TORSO), o.head_neck),                  # Kh, Ch
        link('upper_lower_torso', _unit(UPPER_TORSO), _unit(LOWER_TORSO), o.upper_lower_torso),
        link('upper_torso_thigh', _unit(UPPER_TORSO), _unit(THIGH_PELVIS), o.upper_torso_thigh),
        link('lower_torso_thigh', _unit(LOWER_TORSO), _unit(THIGH_PELVIS), o.lower_torso_thigh),
        link('thigh_seat', _unit(THIGH_PELVIS), _unit(SEAT), o.thigh_seat),               # Kth, Cth
        # ERRATA 6: one attachment point, Y + Xp*theta, Xp positive forward like l1..l4.
        link('seat_suspension', _unit(SEAT), chassis_point(v.seat_x), v.seat),             # Kp, Cp
    ]
    for i in range(N_WHEELS):
        wheel = _unit(WHEEL0 + i)
        elements.append(link(f'suspension_{i + 1}', chassis_point(v.wheel_positions[i]), wheel,
                             v.suspension[i]))                                             # Ki, Ci
        elements.append(link(f'track_{i + 1}', wheel, zero, v.track[i], road=i))          # Kwi, Cwi
    return tuple(elements)


def mass_matrix(params: ModelParams) -> np.ndarray:
    o, v = params.occupant, params.vehicle
    diag = [o.head_mass, o.upper_torso_mass, o.lower_torso_mass, o.thigh_pelvis_mass,
            v.seat_mass, v.chassis_mass, v.pitch_inertia, *v.wheel_masses]
    return np.diag(np.asarray(diag, dtype=float))


def assemble(params: ModelParams) -> MechanicalSystem:
    """M, C, K and the road-input matrices of the 14-dof model."""
    elements = build_elements(params)
    stiffness = np.zeros((N_DOF, N_DOF))
    damping = np.zeros((N_DOF, N_DOF))
    road_stiffness = np.zeros((N_DOF, N_WHEELS))
    road_damping = np.zeros((N_DOF, N_WHEELS))
    for el in elements:
        d = el.direction
        outer = np.outer(d, d)
        stiffness += el.stiffness * outer
        damping += el.damping * outer
        if el.road is not None:
            # Energy 1/2 k (d.q - a)^2 -> generalised force k d a (and c d a').
            road_stiffness[:, el.road] += el.stiffness * d
            road_damping[:, el.road] += el.damping * d
    return MechanicalSystem(mass=mass_matrix(params), damping=damping, stiffness=stiffness,
                            road_stiffness=road_stiffness, road_damping=road_damping,
                            elements=elements, floor_point=chassis_point(params.vehicle.seat_x))
