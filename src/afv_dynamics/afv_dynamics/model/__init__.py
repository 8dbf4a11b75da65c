"""Vehicle-occupant model core (plain numpy/scipy, no rclpy).

>>> from afv_dynamics.model import load_preset, build_model, simulate
>>> model = build_model(load_preset('plausible'))
"""
from afv_dynamics.model.assembly import DOF_NAMES, DOF_SYMBOLS, assemble
from afv_dynamics.model.params import (
    PRESETS,
    ModelParams,
    ParameterFileError,
    load_params,
    load_preset,
)
from afv_dynamics.model.statespace import STATE_NAMES, VehicleOccupantModel, build_model
from afv_dynamics.model.stepper import SimulationResult, Stepper, discretise_foh, simulate

__all__ = ['DOF_NAMES', 'DOF_SYMBOLS', 'PRESETS', 'STATE_NAMES', 'ModelParams',
           'ParameterFileError', 'SimulationResult', 'Stepper', 'VehicleOccupantModel',
           'assemble', 'build_model', 'discretise_foh', 'load_params', 'load_preset', 'simulate']
