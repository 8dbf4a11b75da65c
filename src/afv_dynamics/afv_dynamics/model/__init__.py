"""Vehicle-occupant model core (plain numpy/scipy, no rclpy).

>>> from afv_dynamics.model import load_preset, build_model, simulate
>>> model = build_model(load_preset('plausible'))

The names below load their module on first use (PEP 562, :mod:`afv_interfaces.lazy`):
importing a light submodule (``afv_dynamics.model.params``, which the settings and the
CLI's parsers read) does not pay for scipy (the stepper's matrix exponential).
"""
from afv_interfaces.lazy import lazy_exports

__all__, __getattr__, __dir__ = lazy_exports(__name__, {
    '.assembly': ('DOF_NAMES', 'assemble'),
    '.params': ('PRESETS', 'ModelParams', 'ParameterFileError', 'load_params', 'load_preset'),
    '.statespace': ('VehicleOccupantModel', 'build_model'),
    '.stepper': ('SimulationResult', 'Stepper', 'discretise_foh', 'simulate'),
})
