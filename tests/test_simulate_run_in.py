"""afv-ride simulate: the run-in of a road whose first elevation is not zero.

Oracle for the run-in: the same record from rest through the model core, whose figures
after the start transient (t > 1 s) do not depend on how the run started; a run that meets a
step at t = 0 has a larger peak in its first second (linear model: 5.25 against 3.92 m/s^2).
"""
import json

import numpy as np
import pytest

from afv_dynamics.model.nonlinear import simulate_nonlinear
from afv_dynamics.model.statespace import equilibrium_state
from afv_dynamics.model.stepper import simulate
from afv_ride.cli.main import main
from afv_ride.run.spec import RunSpec

ROAD = {'profile': 'iso8608', 'road_class': 'D', 'speed_kmh': 40.0, 'duration_s': 10.0}


def _run_json(capsys, *argv):
    assert main(['simulate', *argv, '--json']) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.parametrize('model', ['linear', 'nonlinear'])
def test_a_random_road_starts_in_equilibrium_on_its_first_elevation(capsys, model):
    spec = RunSpec.of(**ROAD)
    inputs = spec.wheel_inputs()
    core = spec.build_model()
    run = simulate if model == 'linear' else simulate_nonlinear
    from_rest = np.abs(run(core, inputs.time, inputs.displacement, inputs.velocity)
                       .output('seat.acceleration'))
    steady_peak = from_rest[inputs.time > 1.0].max()
    assert from_rest[inputs.time <= 1.0].max() > 1.2 * steady_peak     # the step at t = 0
    out = _run_json(capsys, '--profile', 'iso8608', '--road-class', 'D', '--speed-kmh', '40',
                    '--duration-s', '10', '--model', model)
    assert out['start']['state'] == 'equilibrium'
    assert out['start']['first_elevation_m'] == pytest.approx(inputs.displacement[0].tolist())
    # No step: the peak is the steady one (its start differs, so its later response too:
    # by ~2e-5 linear, ~7e-3 non-linear, whose contacts follow the start; the step from
    # rest makes the first second's peak > 1.2x it, 5.25 against 3.92 m/s^2 linear).
    assert out['seat']['peak_m_s2'] == pytest.approx(steady_peak, rel=0.02)


def test_equilibrium_state_is_at_rest():
    spec = RunSpec.of(**ROAD)
    model = spec.build_model()
    first = spec.wheel_inputs().displacement[0]
    x0 = equilibrium_state(model, first)
    derivative = model.A @ x0 + model.B @ np.concatenate([first, np.zeros(7)])
    assert np.abs(derivative).max() < 1e-9
    assert np.all(x0[1::2] == 0.0) and np.abs(x0[0::2]).max() > 1e-3


def test_the_paper_track_starts_at_rest(capsys):
    out = _run_json(capsys, '--duration-s', '0.5')
    assert out['start']['state'] == 'rest'
