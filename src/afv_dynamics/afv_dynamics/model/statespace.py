"""The 28-state model x' = A x + B u, y = C x + D u in the paper's state order (eq 15).

States: x[2j] is the displacement and x[2j+1] the velocity of dof j of
:data:`~afv_dynamics.model.assembly.DOF_NAMES` (X1 = Yh, X2 = dYh, ..., X13 = theta,
X14 = dtheta, ..., X28 = dYw7).

Inputs u (14): columns 0..6 are the road displacements a_1..a_7 (m) under the road
wheels, columns 7..13 the road vertical velocities da_i/dt (m/s). Eqs 8-14 drive each
track pad with Kw_i a_i + Cw_i da_i/dt; the printed B of eq 16 keeps only the
Kw_i/mw_i a_i part (ERRATA 2), available as ``input_mode='paper'`` (velocity columns
then have no effect).

Outputs y: ``<dof>.displacement``, ``<dof>.velocity``, ``<dof>.acceleration`` for each
of the 14 dof, ``floor.*`` for the chassis floor under the seat (Y + Xp theta) and
``seat_travel.*`` for the seat relative to that floor (Yp - Y - Xp theta).
Pitch follows the paper: positive theta is nose up (a point at x moves by x*theta);
m, m/s, m/s^2 and rad, rad/s, rad/s^2.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from afv_dynamics.model.assembly import (
    DOF_NAMES,
    N_DOF,
    SEAT,
    MechanicalSystem,
    assemble,
)
from afv_dynamics.model.params import N_WHEELS, ModelParams

INPUT_MODES = ('full', 'paper')
#: The model kinds of ``afv-ride simulate --model`` (:mod:`afv_dynamics.model.nonlinear`
#: steps the second); here, beside the input modes, because the CLI's parser reads it
#: without importing the stepper (scipy).
MODELS = ('linear', 'nonlinear')
N_STATES = 2 * N_DOF
N_INPUTS = 2 * N_WHEELS
QUANTITIES = ('displacement', 'velocity', 'acceleration')



@dataclass(frozen=True)
class VehicleOccupantModel:
    """Continuous-time state-space model of the vehicle-occupant composite."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    output_names: tuple[str, ...]
    params: ModelParams
    mechanics: MechanicalSystem
    input_mode: str = 'full'
    _index: dict[str, int] = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        self._index.update({name: i for i, name in enumerate(self.output_names)})

    def output_index(self, name: str) -> int:
        try:
            return self._index[name]
        except KeyError:
            raise KeyError(f'unknown output {name!r}; expected one of: '
                           f'{", ".join(self.output_names)}') from None

    def output_indices(self, names: list[str] | tuple[str, ...] | None) -> list[int]:
        if names is None:
            return list(range(len(self.output_names)))
        return [self.output_index(n) for n in names]


def _second_order_to_state_space(mech: MechanicalSystem, input_mode: str
                                 ) -> tuple[np.ndarray, np.ndarray]:
    minv = np.diag(1.0 / np.diag(mech.mass))   # M is diagonal (lumped masses)
    a = np.zeros((N_STATES, N_STATES))
    b = np.zeros((N_STATES, N_INPUTS))
    pos, vel = np.arange(0, N_STATES, 2), np.arange(1, N_STATES, 2)
    a[pos, vel] = 1.0
    a[np.ix_(vel, pos)] = -minv @ mech.stiffness
    a[np.ix_(vel, vel)] = -minv @ mech.damping
    b[vel, :N_WHEELS] = minv @ mech.road_stiffness
    if input_mode == 'full':
        b[vel, N_WHEELS:] = minv @ mech.road_damping
    return a, b


def _outputs(a: np.ndarray, b: np.ndarray, floor: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
    rows_c, rows_d, names = [], [], []
    zero_d = np.zeros(b.shape[1])

    def add(name: str, c_row: np.ndarray, d_row: np.ndarray) -> None:
        names.append(name)
        rows_c.append(c_row)
        rows_d.append(d_row)

    for j, dof in enumerate(DOF_NAMES):
        add(f'{dof}.displacement', np.eye(N_STATES)[2 * j], zero_d)
        add(f'{dof}.velocity', np.eye(N_STATES)[2 * j + 1], zero_d)
        add(f'{dof}.acceleration', a[2 * j + 1], b[2 * j + 1])
    # A point p.q of the dofs: displacement p.q, velocity p.q', acceleration p.q''.
    pos_sel = np.zeros((N_DOF, N_STATES))
    pos_sel[np.arange(N_DOF), np.arange(0, N_STATES, 2)] = 1.0
    vel_sel = np.zeros((N_DOF, N_STATES))
    vel_sel[np.arange(N_DOF), np.arange(1, N_STATES, 2)] = 1.0
    acc_c, acc_d = a[1::2], b[1::2]
    for prefix, point, quantities in (
            ('floor', floor, QUANTITIES),
            ('seat_travel', np.eye(N_DOF)[SEAT] - floor, QUANTITIES[:2])):
        add(f'{prefix}.displacement', point @ pos_sel, zero_d)
        add(f'{prefix}.velocity', point @ vel_sel, zero_d)
        if 'acceleration' in quantities:
            add(f'{prefix}.acceleration', point @ acc_c, point @ acc_d)
    return np.array(rows_c), np.array(rows_d), tuple(names)


def build_model(params: ModelParams, input_mode: str = 'full') -> VehicleOccupantModel:
    """The 28-state model of ``params``.

    ``input_mode='full'`` drives the track pads with road displacement and velocity
    (eqs 8-14); ``'paper'`` reproduces the printed B of eq 16 (displacement only).
    """
    if input_mode not in INPUT_MODES:
        raise ValueError(f'input_mode: expected one of {INPUT_MODES}, got {input_mode!r}')
    mech = assemble(params)
    a, b = _second_order_to_state_space(mech, input_mode)
    c, d, names = _outputs(a, b, mech.floor_point)
    return VehicleOccupantModel(A=a, B=b, C=c, D=d, output_names=names, params=params,
                                mechanics=mech, input_mode=input_mode)


def equilibrium_state(model: VehicleOccupantModel, road_displacement: np.ndarray) -> np.ndarray:
    """The state (28) at rest in static equilibrium on road displacements a_i (m, 7).

    K q = Kr a, velocities zero: a run started here on a road whose first elevation is not
    zero meets no step at t = 0 (the run-in of random and tabulated roads).
    """
    a = np.asarray(road_displacement, dtype=float).reshape(N_WHEELS)
    mech = model.mechanics
    x = np.zeros(N_STATES)
    x[0::2] = np.linalg.solve(mech.stiffness, mech.road_stiffness @ a)
    return x
