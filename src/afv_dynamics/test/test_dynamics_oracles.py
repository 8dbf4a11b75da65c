"""Time stepping against frequency response, energy balance and the FOH error order."""
import numpy as np
import pytest

from afv_dynamics.model import Stepper, build_model, load_preset, simulate
from afv_dynamics.model.freqresp import wheel_frequency_response

OMEGA = 17.45          # rad/s, the paper's forcing frequency (40 km/h over 4 m pitch)
AMPLITUDE = 0.15       # m
LAGS = (2.5 - np.array([2.5, 1.7, 0.8, 0.0, -0.8, -1.6, -2.7])) / 11.11


def _steady_state(model, t, outputs):
    """Steady state from the frequency response: complex state and output phasors."""
    f = OMEGA / (2 * np.pi)
    s = 1j * OMEGA
    phasor = AMPLITUDE * np.exp(-1j * OMEGA * LAGS)       # a_i = Im(phasor e^{jwt})
    u = np.concatenate([phasor, s * phasor])
    x_ph = np.linalg.solve(s * np.eye(28) - model.A, model.B @ u)
    h = wheel_frequency_response(model, [f], outputs)[0]   # (n_out, 7)
    y_ph = h @ phasor
    return x_ph, y_ph


def _run(model, dt, duration, x0):
    t = np.arange(0.0, duration + dt / 2, dt)
    arg = OMEGA * (t[:, None] - LAGS[None, :])
    disp, vel = AMPLITUDE * np.sin(arg), AMPLITUDE * OMEGA * np.cos(arg)
    return t, simulate(model, t, disp, vel, x0=x0)


@pytest.mark.parametrize('preset', ['paper', 'plausible'])
def test_time_response_matches_frequency_response(preset):
    """Started on the steady state of |H(jw)|, the FOH run stays on it (1e-6 at 0.1 ms)."""
    model = build_model(load_preset(preset).with_seat(x=0.7))
    outputs = ['seat.acceleration', 'head.acceleration', 'chassis_bounce.displacement',
               'chassis_pitch.displacement', 'wheel_5.displacement']
    x_ph, y_ph = _steady_state(model, None, outputs)
    errors = []
    for dt in (4e-4, 2e-4, 1e-4):
        t, res = _run(model, dt, 2 * np.pi / OMEGA * 3, x0=x_ph.imag)
        err = 0.0
        for name, ph in zip(outputs, y_ph, strict=True):
            expected = np.imag(ph * np.exp(1j * OMEGA * t))
            err = max(err, np.max(np.abs(res.output(name) - expected)) / abs(ph))
        errors.append(err)
    assert errors[-1] < 1e-6
    # First-order hold: the error falls like dt^2 (ratio 4 per halving).
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    np.testing.assert_allclose(ratios, 4.0, rtol=0.1)


def test_from_rest_converges_to_the_frequency_response_amplitude_and_phase():
    model = build_model(load_preset('plausible'))
    dt = 1e-3
    t, res = _run(model, dt, 40.0, x0=None)
    _, y_ph = _steady_state(model, None, ['seat.acceleration'])
    tail = t > 40.0 - 2 * np.pi / OMEGA * 5
    # Least-squares fit of sin/cos over the last five periods: amplitude and phase.
    basis = np.column_stack([np.sin(OMEGA * t[tail]), np.cos(OMEGA * t[tail])])
    coef, *_ = np.linalg.lstsq(basis, res.output('seat.acceleration')[tail], rcond=None)
    amplitude = np.hypot(*coef)
    phase = np.arctan2(coef[1], coef[0])
    assert amplitude == pytest.approx(abs(y_ph[0]), rel=1e-4)
    assert phase == pytest.approx(np.angle(y_ph[0]), abs=1e-4)


@pytest.mark.parametrize('preset', ['paper', 'plausible'])
def test_damping_dissipates_energy(preset):
    """Free response: E = T + V never increases, and E(0) - E(t) = integral of q'C q'."""
    model = build_model(load_preset(preset))
    mech = model.mechanics
    rng = np.random.default_rng(7)
    x0 = rng.normal(size=28) * 1e-2
    stepper = Stepper(model, x0=x0)
    stepper.reset(np.zeros(14))
    dt, n = 2e-4, 10000
    states = [stepper.x.copy()]
    for _ in range(n):
        stepper.step(dt, np.zeros(14))
        states.append(stepper.x.copy())
    x = np.array(states)
    q, v = x[:, 0::2], x[:, 1::2]
    energy = 0.5 * np.einsum('ki,ij,kj->k', v, mech.mass, v) \
        + 0.5 * np.einsum('ki,ij,kj->k', q, mech.stiffness, q)
    assert np.all(np.diff(energy) <= 1e-12 * energy[0])
    power = np.einsum('ki,ij,kj->k', v, mech.damping, v)
    dissipated = np.concatenate([[0.0], np.cumsum((power[1:] + power[:-1]) / 2 * dt)])
    np.testing.assert_allclose(energy[0] - energy, dissipated, atol=2e-3 * energy[0])


def test_stepper_with_varying_dt_matches_lsim_segments():
    """Steps of changing length == scipy's own FOH (lsim) run segment by segment."""
    from scipy.signal import lsim
    model = build_model(load_preset('paper'))
    system = (model.A, model.B, model.C, model.D)
    steps = [5e-4] * 40 + [1e-3] * 30 + [2e-3] * 20 + [7e-4] * 40
    t = np.concatenate([[0.0], np.cumsum(steps)])
    u = np.hstack([np.sin(3 * t[:, None] + np.arange(7)) * 0.05,
                   3 * np.cos(3 * t[:, None] + np.arange(7)) * 0.05])
    stepper = Stepper(model)
    ys = [stepper.reset(u[0])]
    for k in range(1, len(t)):
        ys.append(stepper.step(t[k] - t[k - 1], u[k]))
    ys = np.array(ys)
    x0, start, pieces = np.zeros(28), 0, []
    for n in (40, 30, 20, 40):
        seg = slice(start, start + n + 1)
        _, y, x = lsim(system, u[seg], t[seg] - t[start], X0=x0, interp=True)
        pieces.append(y if start == 0 else y[1:])   # segments share their end samples
        x0, start = x[-1], start + n
    y_ref = np.vstack(pieces)
    np.testing.assert_allclose(ys, y_ref, rtol=1e-8, atol=1e-9 * np.abs(y_ref).max())


@pytest.mark.parametrize('dt', [1e-4, 1e-2, 1.0])
def test_paper_preset_fast_poles_are_stepped_exactly_at_any_step(dt):
    """Free response from x0: the stepper equals expm(A t) x0 whatever the step length."""
    from scipy.linalg import expm
    model = build_model(load_preset('paper'))
    assert np.linalg.eigvals(model.A).real.max() < 0
    x0 = np.random.default_rng(1).normal(size=28)
    stepper = Stepper(model, x0=x0)
    stepper.reset(np.zeros(14))
    for _ in range(50):
        stepper.step(dt, np.zeros(14))
    expected = expm(model.A * 50 * dt) @ x0
    np.testing.assert_allclose(stepper.x, expected, rtol=1e-8, atol=1e-10 * np.abs(x0).max())
