"""The base motion Xr(t) that drives the 2-dof occupant-seat model (Fig. 2).

Two bases (:data:`BASES`):

* ``'track'``: the road profile itself, sampled at one ground point moving at the vehicle
  speed, applied directly to the seat spring Kt. This is what the paper did for its case
  study and Figs 8(a)/9 (ERRATA 11): the chassis, its suspension and the track pads are left
  out, so the seat sees the full 0.15 m track swing.
* ``'floor'``: the chassis floor under the seat, Y + Xp theta (m) and its velocity (m/s),
  from the 14-dof model (:mod:`afv_dynamics.model`) driven by the same road under all seven
  wheels (wheel i lag_i = (x_1 - x_i)/V later, ERRATA 3, 4). This is the physically
  meaningful base: the seat suspension is bolted to the floor, not to the ground.

The floor motion is computed once, with the preset's own seat and occupant, and then treated
as prescribed: a 2-dof seat with other parameters does not feed back on the chassis. The
error of that is of the order of the seat-plus-occupant mass over the chassis mass
(71 kg / 10 t for the presets). With the 14-dof occupant lumped into one rigid mass and the
seat damper included (``SeatModel2Dof.from_composite(params, include_seat_damping=True)``),
the 2-dof model on the floor base reproduces the 14-dof seat response (tested).

The random road (``iso8608``) starts at a non-zero elevation; its elevation is faded in
with a half-cosine over the first ``fade_in`` seconds (velocity consistently), so that the
run does not begin with a step. The paper track starts flat and is not faded.

Plain numpy/scipy; uses :mod:`afv_dynamics.model` and :mod:`afv_terrain` (not afv_ride).
"""
from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from afv_dynamics.model import ModelParams, build_model, load_preset, simulate
from afv_seat_opt.errors import SeatOptError, check_nonnegative, check_positive
from afv_seat_opt.settings import BASES, ROADS, InvariantRunSettings
from afv_seat_opt.two_dof import RATE_HZ, SETTLE_S, SeatModel2Dof
from afv_terrain.profiles import ProfileError, make_profile
from afv_terrain.wheels import WheelSampler

__all__ = ['BASES', 'ROADS', 'ENDING_ROADS', 'BaseMotion', 'track_base', 'floor_base',
           'make_base', 'base_response', 'describe_base']

#: Roads whose content ends (a run covers the crossing and settles); the others (iso8608:
#: a random road, periodic beyond its length) run for a fixed time and are faded in.
ENDING_ROADS = ('paper-track',)
#: Record length (s) of a random road when no duration is given.
DEFAULT_UNBOUNDED_DURATION = 10.0
DEFAULT_RATE = RATE_HZ
DEFAULT_SETTLE = SETTLE_S
DEFAULT_FADE_IN = 1.0
#: The defaults of the request's before/after run (road, speed, preset, base).
_RUN = InvariantRunSettings()


@dataclass(frozen=True)
class BaseMotion:
    """A sampled base motion: ``t`` (s), ``displacement`` Xr (m), ``velocity`` Xr' (m/s).

    ``kind`` is 'track' or 'floor'; ``info`` states road, speed, preset and how it was made.
    """

    kind: str
    t: np.ndarray
    displacement: np.ndarray
    velocity: np.ndarray
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def rate(self) -> float:
        """Sample rate (Hz)."""
        return float((self.t.size - 1) / (self.t[-1] - self.t[0]))

    def __iter__(self) -> Iterator[np.ndarray]:
        """``t, displacement, velocity = base``."""
        return iter((self.t, self.displacement, self.velocity))


def _profile(road: str, road_options: dict[str, Any] | None):
    if road not in ROADS:
        raise SeatOptError(f'road: expected one of {ROADS}, got {road!r}')
    try:
        return make_profile(road, **(road_options or {}))
    except ProfileError as exc:
        raise SeatOptError(f'road_options: {exc}') from None


def _duration(road: str, profile, duration, speed: float, extra_length: float,
              settle: float) -> float:
    if duration is not None:
        return check_positive(duration, 'duration')
    if road in ENDING_ROADS:
        return (profile.length + extra_length) / speed + settle
    return DEFAULT_UNBOUNDED_DURATION


def _fade(t: np.ndarray, fade_in: float) -> tuple[np.ndarray, np.ndarray]:
    """Half-cosine window w(t) rising 0 -> 1 over ``fade_in`` s, and dw/dt."""
    if fade_in <= 0.0:
        return np.ones_like(t), np.zeros_like(t)
    inside = t < fade_in
    phase = np.pi * np.clip(t / fade_in, 0.0, 1.0)
    w = np.where(inside, 0.5 * (1.0 - np.cos(phase)), 1.0)
    dw = np.where(inside, 0.5 * np.pi / fade_in * np.sin(phase), 0.0)
    return w, dw


def _samples(duration: float, rate: float) -> np.ndarray:
    n = max(2, round(duration * rate))
    return np.arange(n) / rate


def _road_info(road: str, profile, speed_kmh: float) -> dict[str, Any]:
    return {'road': road, 'speed_kmh': speed_kmh, 'profile': profile.describe()}


def track_base(road: str = _RUN.road, speed_kmh: float = _RUN.speed_kmh,
               duration: float | None = None, rate: float = DEFAULT_RATE, *,
               road_options: dict[str, Any] | None = None, settle: float = DEFAULT_SETTLE,
               fade_in: float = DEFAULT_FADE_IN) -> BaseMotion:
    """The road profile under one ground point x = V t, applied directly (the paper's base).

    For the paper track this is :func:`afv_seat_opt.two_dof.paper_track_base` (delay 0):
    the two (1 - cos) waves, 0..0.15 m. ``duration`` defaults to the crossing plus
    ``settle`` s (paper track) or :data:`DEFAULT_UNBOUNDED_DURATION` (iso8608).
    """
    speed_kmh = check_positive(speed_kmh, 'speed_kmh')
    rate = check_positive(rate, 'rate')
    settle = check_nonnegative(settle, 'settle')
    fade_in = check_nonnegative(fade_in, 'fade_in')
    profile = _profile(road, road_options)
    speed = speed_kmh / 3.6
    t = _samples(_duration(road, profile, duration, speed, 0.0, settle), rate)
    z = profile.elevation(speed * t)
    dz = speed * profile.slope(speed * t)
    info = {**_road_info(road, profile, speed_kmh), 'base': 'track', 'preset': None,
            'description': 'road profile applied directly to the 2-dof base (as the paper, '
                           'ERRATA 11)'}
    if road not in ENDING_ROADS:
        w, dw = _fade(t, fade_in)
        z, dz = w * z, w * dz + dw * z
        info['fade_in_s'] = fade_in
    return BaseMotion('track', t, z, dz, info)


def floor_base(preset: Any = _RUN.preset, road: str = _RUN.road,
               speed_kmh: float = _RUN.speed_kmh,
               duration: float | None = None, rate: float = DEFAULT_RATE, *,
               road_options: dict[str, Any] | None = None, settle: float = DEFAULT_SETTLE,
               fade_in: float = DEFAULT_FADE_IN, input_mode: str = 'full') -> BaseMotion:
    """Floor motion under the seat, Y + Xp theta and Y' + Xp theta', from the 14-dof model.

    ``preset``: a preset name ('paper', 'plausible'), a YAML path or a
    :class:`~afv_dynamics.model.params.ModelParams`. The road runs under all seven wheels
    at ``speed_kmh``; ``duration`` defaults to the time until the last wheel has left the
    paper track plus ``settle`` s (iso8608: :data:`DEFAULT_UNBOUNDED_DURATION`). ``rate`` in Hz.
    Exact first-order-hold stepping of the 28-state model from rest.
    """
    speed_kmh = check_positive(speed_kmh, 'speed_kmh')
    rate = check_positive(rate, 'rate')
    settle = check_nonnegative(settle, 'settle')
    fade_in = check_nonnegative(fade_in, 'fade_in')
    if isinstance(preset, ModelParams):
        params, preset_name = preset, preset.name
    else:
        params, preset_name = load_preset(str(preset)), str(preset)
    profile = _profile(road, road_options)
    positions = np.asarray(params.vehicle.wheel_positions, dtype=float)
    sampler = WheelSampler(profile, positions, speed_kmh / 3.6)
    duration = _duration(road, profile, duration, sampler.speed, float(sampler.offsets[-1]),
                         settle)
    t = _samples(duration, rate)
    wheels = sampler.sample(t)
    disp, vel = wheels.displacement, wheels.velocity
    info = {**_road_info(road, profile, speed_kmh), 'base': 'floor', 'preset': preset_name,
            'seat_x_m': params.vehicle.seat_x, 'input_mode': input_mode,
            'floor_computed_with': {'seat_stiffness': params.vehicle.seat.stiffness,
                                    'seat_damping': params.vehicle.seat.damping},
            'description': 'chassis floor under the seat (Y + Xp theta) of the 14-dof model, '
                           'prescribed to the 2-dof base (no feedback of the 2-dof seat)'}
    if road not in ENDING_ROADS:
        w, dw = _fade(t, fade_in)
        disp, vel = w[:, None] * disp, w[:, None] * vel + dw[:, None] * disp
        info['fade_in_s'] = fade_in
    try:
        model = build_model(params, input_mode=input_mode)
    except ValueError as exc:
        raise SeatOptError(str(exc)) from None
    res = simulate(model, t, disp, vel)
    return BaseMotion('floor', t, res.output('floor.displacement'),
                      res.output('floor.velocity'), info)


def make_base(base: str = _RUN.base, preset: Any = _RUN.preset, road: str = _RUN.road,
              speed_kmh: float = _RUN.speed_kmh, duration: float | None = None,
              rate: float = DEFAULT_RATE, **options) -> BaseMotion:
    """:func:`track_base` or :func:`floor_base` by name (``preset`` only matters for 'floor')."""
    if base not in BASES:
        raise SeatOptError(f'base: expected one of {BASES}, got {base!r}')
    if base == 'track':
        return track_base(road, speed_kmh, duration, rate, **options)
    return floor_base(preset, road, speed_kmh, duration, rate, **options)


def base_response(model: SeatModel2Dof, base: BaseMotion) -> dict[str, np.ndarray]:
    """Response of a :class:`~afv_seat_opt.two_dof.SeatModel2Dof` to ``base``, from rest."""
    return model.simulate(base.t, base.displacement, base.velocity)


def describe_base(base: BaseMotion) -> dict[str, Any]:
    """JSON-ready description (no arrays)."""
    return {**base.info, 'rate_hz': base.rate, 'duration_s': base.t.size / base.rate}
