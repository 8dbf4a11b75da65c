"""The offline run: the model core's batch simulation on a run's road (no rclpy)."""
from __future__ import annotations

from typing import TYPE_CHECKING

from afv_dynamics.model.statespace import build_model

if TYPE_CHECKING:   # the stepper (scipy.linalg) is imported when a run is simulated
    from afv_dynamics.model.stepper import SimulationResult
    from afv_ride.run.spec import RunSpec
    from afv_terrain.wheels import WheelInputs


def run_offline(spec: RunSpec) -> tuple[WheelInputs, SimulationResult]:
    """Batch simulation of the model core on the run's road."""
    from afv_dynamics.model.stepper import simulate
    params = spec.params()
    inputs = spec.wheel_inputs(params)
    model = build_model(params, input_mode=spec.input_mode)
    return inputs, simulate(model, inputs.time, inputs.displacement, inputs.velocity)
