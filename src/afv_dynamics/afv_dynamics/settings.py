"""The dynamics node's settings as typed specs (:mod:`afv_interfaces.specs`), no rclpy.

:class:`ModelSettings` is what defines the model of a run (preset, input mode, seat Kp, Cp,
Xp): the dynamics node's parameters of the same names, the ``--preset``, ``--input-mode``
and ``--seat-*`` options of ``afv-ride simulate``/``ride`` and the model part of
:class:`afv_ride.run.spec.RunSpec` are generated from it. :class:`DynamicsNodeSettings` holds
the node's own stream settings. Each default, unit and range is written here once.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from afv_dynamics.lag import DEFAULT_MAX_LAG_S
from afv_dynamics.model.params import (
    PRESETS,
    SEAT_DAMPING_MAX,
    SEAT_STIFFNESS_MAX,
    ModelParams,
    load_preset,
)
from afv_dynamics.model.statespace import INPUT_MODES
from afv_interfaces.specs import Settings, setting

#: The model of a run unless told otherwise (Table 3 with its suspension columns swapped).
DEFAULT_PRESET = PRESETS[1]
#: ModelParams.with_seat's names of the seat overrides, by setting.
_SEAT_OVERRIDES = {'seat_x_m': 'seat_x', 'seat_stiffness_n_per_m': 'seat_stiffness',
                   'seat_damping_n_s_per_m': 'seat_damping'}


@dataclass(frozen=True)
class ModelSettings(Settings):
    """The 14-dof model of a run: preset, input mode and the seat overrides (none: preset)."""

    preset: str = setting(
        DEFAULT_PRESET, "model parameters: 'paper' (Tables 1 and 3 as printed), 'plausible' "
        '(Table 3 suspension stiffness and damping swapped, ERRATA 8) or a YAML parameter file')
    input_mode: str = setting(
        INPUT_MODES[0], "'full': road displacement and velocity drive the track pads (eqs "
        "8-14); 'paper': the printed B of eq 16 (ERRATA 2)", choices=INPUT_MODES)
    seat_x_m: float | None = setting(
        None, 'seat position Xp ahead of the chassis c.g., between the rear and front road '
        'wheels of the preset (none: the preset value)', unit='m')
    seat_stiffness_n_per_m: float | None = setting(
        None, 'seat suspension stiffness Kp (none: the preset value)', unit='N/m', above=0.0,
        maximum=SEAT_STIFFNESS_MAX)
    seat_damping_n_s_per_m: float | None = setting(
        None, 'seat suspension damping Cp (none: the preset value)', unit='N s/m', above=0.0,
        maximum=SEAT_DAMPING_MAX)

    def params(self, labels: Mapping[str, str] | None = None) -> ModelParams:
        """The preset with the seat overrides (reads the preset file; checks Xp on the hull).

        Errors name ``labels[field]`` when given (the CLI's options), else the field.
        """
        labels = labels or {}
        names = {old: labels.get(new, new) for new, old in _SEAT_OVERRIDES.items()}
        return load_preset(self.preset).with_seat(
            stiffness=self.seat_stiffness_n_per_m, damping=self.seat_damping_n_s_per_m,
            x=self.seat_x_m, labels=names)


@dataclass(frozen=True)
class DynamicsNodeSettings(Settings):
    """How the dynamics node watches its input stream and what it publishes when."""

    gap_factor: float = setting(1.5, 'a step longer than this many nominal periods is '
                                'reported as a gap', minimum=1.01, maximum=1000.0)
    state_divisor: int = setting(10, 'publish state and body accelerations every N samples',
                                 minimum=1, maximum=100000)
    comfort_period_s: float = setting(1.0, 'period of the comfort and diagnostics messages '
                                      '(input time)', unit='s', minimum=0.01, maximum=3600.0)
    idle_reset_s: float = setting(2.0, 'wall time without input after which the next input '
                                  'starts a new run (0 = never)', unit='s', minimum=0.0,
                                  maximum=3600.0)
    max_lag_s: float = setting(DEFAULT_MAX_LAG_S, 'real-time runs: /diagnostics warns when '
                               'the output lags the wall clock by more than this', unit='s',
                               minimum=1e-4, maximum=3600.0)
    use_optimiser_result: bool = setting(False, 'take the seat suspension Kp, Cp from '
                                         '/seat_optimiser/result')
    exit_when_done: bool = setting(False, "end the run when the terrain's 'done' status has "
                                   'come and every sample up to it is stepped (or the input '
                                   'went idle), publish its final status and exit')
