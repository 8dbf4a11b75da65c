"""The vehicle of a ride-limit case: a small frozen description, its responses cached.

A case must be a pure function of small frozen dataclasses (a sweep sends thousands of
them to worker processes), so the vehicle travels as :class:`VehicleSpec` (preset name or
file, input mode, seat overrides) and each process builds and caches what it needs: the
model's seat frequency response (one eigendecomposition per vehicle, reused for every
speed and road) and the displacement-driven state space of the obstacle runs.

The limit code only needs, from any vehicle (the 14-dof model or, in the tests, a
single-degree-of-freedom quarter model):

* ``seat_response(freq_hz, speed_m_s)``: complex seat acceleration per unit road elevation,
  (F,), the wheels meeting one road one after another (random terrain);
* ``displacement_system()``: a :class:`DisplacementSystem` (obstacles);
* ``describe()``: a dict for the report.
"""
from __future__ import annotations

import functools
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from afv_dynamics.model import ModelParams, VehicleOccupantModel, build_model, load_preset
from afv_dynamics.model.freqresp import FrequencyResponse
from afv_dynamics.model.params import N_WHEELS
from afv_dynamics.settings import ModelSettings
from afv_interfaces.specs import field
from afv_terrain.wheels import wheel_lags

from .criteria import RideLimitError

SEAT_ACCELERATION = 'seat.acceleration'
INPUT_MODES = ('full', 'paper')


@dataclass(frozen=True)
class DisplacementSystem:
    """x' = A x + B a, y = c x + d a: one output driven by the road displacements a only.

    ``offsets_m[i]`` is how far wheel i is behind the first (x_1 - x_i >= 0, m).
    """

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray
    offsets_m: np.ndarray

    @classmethod
    def eliminate_velocity(cls, a: ArrayLike, b_disp: ArrayLike, b_vel: ArrayLike,
                           c: ArrayLike, d_disp: ArrayLike, d_vel: ArrayLike,
                           offsets_m: ArrayLike) -> DisplacementSystem:
        """The same system without the road-velocity input (exact, any road a(t)).

        With x~ = x - B_v a: x~' = A x~ + (B_d + A B_v) a, y = c x~ + (d_d + c B_v) a, so a
        road whose slope is unbounded (a half-round's edges) needs no velocity samples.
        Needs d_v = 0: the output may not feed through the road velocity.
        """
        a = np.asarray(a, dtype=float)
        b_vel = np.asarray(b_vel, dtype=float)
        c = np.asarray(c, dtype=float).reshape(-1)
        if np.any(np.asarray(d_vel) != 0):
            raise RideLimitError('the output feeds the road velocity through directly '
                                 '(d_v != 0): it cannot be driven by displacement only')
        return cls(a=a, b=np.asarray(b_disp, dtype=float) + a @ b_vel, c=c,
                   d=np.asarray(d_disp, dtype=float).reshape(-1) + c @ b_vel,
                   offsets_m=np.asarray(offsets_m, dtype=float))


@dataclass(frozen=True)
class VehicleSpec:
    """The 14-dof model: preset (name or YAML file), input mode and seat overrides.

    ``None`` keeps the preset's seat stiffness Kp (N/m), damping Cp (N s/m), position Xp (m).
    """

    preset: str = field(ModelSettings, 'preset').default        # the run's (one source)
    input_mode: str = field(ModelSettings, 'input_mode').default
    seat_stiffness: float | None = None
    seat_damping: float | None = None
    seat_x: float | None = None

    def params(self, labels: Mapping[str, str] | None = None) -> ModelParams:
        """The parameters (errors name ``labels[field]``, the CLI's options, when given)."""
        if self.input_mode not in INPUT_MODES:
            label = (labels or {}).get('input_mode', 'input_mode')
            raise RideLimitError(f'{label}: expected one of {", ".join(INPUT_MODES)}, got '
                                 f'{self.input_mode!r}')
        return load_preset(self.preset).with_seat(
            stiffness=self.seat_stiffness, damping=self.seat_damping, x=self.seat_x,
            labels=labels)

    def validate(self, labels: Mapping[str, str] | None = None) -> VehicleSpec:
        self.params(labels)
        return self

    def model(self) -> VehicleOccupantModel:
        return _model(self)

    def wheel_offsets_m(self) -> np.ndarray:
        """x_1 - x_i for the seven wheels (m): the lags at 1 m/s."""
        return wheel_lags(_params(self).vehicle.wheel_positions, 1.0)

    def frequency_response(self) -> FrequencyResponse:
        """Seat acceleration per unit road displacement at each wheel (cached per process)."""
        return _seat_response(self)

    def seat_response(self, freq_hz: ArrayLike, speed_m_s: float) -> np.ndarray:
        """Seat acceleration per unit elevation of one road at ``speed_m_s``, (F,)."""
        freq = np.asarray(freq_hz, dtype=float)
        lags = wheel_lags(_params(self).vehicle.wheel_positions, speed_m_s)
        return self.frequency_response().road(freq, lags)[:, 0]

    def displacement_system(self) -> DisplacementSystem:
        return _displacement_system(self)

    def describe(self) -> dict:
        params = _params(self)
        seat = params.vehicle.seat
        return {'preset': self.preset, 'input_mode': self.input_mode,
                'seat_stiffness': seat.stiffness, 'seat_damping': seat.damping,
                'seat_x': params.vehicle.seat_x}


@functools.lru_cache(maxsize=64)
def _params(spec: VehicleSpec) -> ModelParams:
    return spec.params()


@functools.lru_cache(maxsize=64)
def _model(spec: VehicleSpec) -> VehicleOccupantModel:
    return build_model(_params(spec), input_mode=spec.input_mode)


@functools.lru_cache(maxsize=64)
def _seat_response(spec: VehicleSpec) -> FrequencyResponse:
    return FrequencyResponse.of_model(_model(spec), [SEAT_ACCELERATION])


@functools.lru_cache(maxsize=64)
def _displacement_system(spec: VehicleSpec) -> DisplacementSystem:
    model = _model(spec)
    row = model.output_index(SEAT_ACCELERATION)
    return DisplacementSystem.eliminate_velocity(
        model.A, model.B[:, :N_WHEELS], model.B[:, N_WHEELS:], model.C[row],
        model.D[row, :N_WHEELS], model.D[row, N_WHEELS:], spec.wheel_offsets_m())
