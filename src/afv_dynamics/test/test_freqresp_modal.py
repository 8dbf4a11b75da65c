"""The precomputed frequency response against per-frequency solves, closed forms and scipy."""
import warnings

import numpy as np
import pytest
from scipy import signal

from afv_dynamics.model import DOF_NAMES, build_model, load_preset
from afv_dynamics.model.freqresp import FrequencyResponse, wheel_frequency_response

DISPLACEMENTS = [f'{dof}.displacement' for dof in DOF_NAMES]      # the 14 dof
FREQ = np.geomspace(0.01, 1000.0, 2000)


def per_frequency_solve(model, freq, outputs):
    """The definition, one 28 x 28 solve per frequency (independent of the module)."""
    rows = model.output_indices(outputs)
    c, d = model.C[rows], model.D[rows]
    out = np.empty((freq.size, len(rows), 7), dtype=complex)
    for k, f in enumerate(freq):
        s = 2j * np.pi * f
        x = np.linalg.solve(s * np.eye(28) - model.A, model.B[:, :7] + s * model.B[:, 7:])
        out[k] = c @ x + d[:, :7] + s * d[:, 7:]
    return out


def response_error(h, reference):
    """Per response (output, wheel): max_f |h - ref| / max_f |ref|; the worst of them."""
    return float(np.max(np.abs(h - reference).max(axis=0) / np.abs(reference).max(axis=0)))


@pytest.mark.parametrize('preset', ['paper', 'plausible'])
def test_the_98_responses_match_the_per_frequency_solve(preset):
    model = build_model(load_preset(preset))
    response = FrequencyResponse.of_model(model, DISPLACEMENTS)
    assert response.method == 'modal', response.reason
    reference = per_frequency_solve(model, FREQ, DISPLACEMENTS)
    assert response_error(response(FREQ), reference) <= 1e-9
    # Acceleration outputs carry the direct terms D_d + s D_v (wheel accelerations).
    outputs = ['seat.acceleration', 'head.acceleration', 'wheel_1.acceleration',
               'floor.acceleration', 'seat_travel.displacement']
    assert response_error(FrequencyResponse.of_model(model, outputs)(FREQ),
                          per_frequency_solve(model, FREQ, outputs)) <= 1e-9


@pytest.mark.parametrize('preset', ['paper', 'plausible'])
def test_one_decomposition_serves_many_grids(preset):
    """Speeds change the grid only: a second grid from the same object is as accurate."""
    model = build_model(load_preset(preset).with_seat(x=0.7), input_mode='paper')
    response = FrequencyResponse.of_model(model, ['seat.acceleration', 'head.displacement'])
    for speed in (3.0, 20.0):
        freq = np.geomspace(0.011, 2.83, 500) * speed
        assert response_error(response(freq),
                              per_frequency_solve(model, freq, response.output_names)) <= 1e-9


def test_wheel_frequency_response_keeps_its_contract():
    model = build_model(load_preset('plausible'))
    freq = np.array([0.0, 1.0, 7.5])
    np.testing.assert_allclose(wheel_frequency_response(model, freq, ['head.displacement']),
                               per_frequency_solve(model, freq, ['head.displacement']),
                               rtol=1e-10, atol=1e-14)
    with pytest.raises(ValueError, match='freq_hz'):
        wheel_frequency_response(model, [-1.0])


def critically_damped(natural_hz=3.0):
    """Mass m x'' + c x' + k x = k a + c a' with c = 2 sqrt(k m): A is defective."""
    k = (2 * np.pi * natural_hz) ** 2
    c = 2 * np.sqrt(k)
    a = np.array([[0.0, 1.0], [-k, -c]])
    system = {'a': a, 'b_disp': [[0.0], [k]], 'b_vel': [[0.0], [c]],
              'c': np.vstack([[1.0, 0.0], a[1]]), 'd_disp': [[0.0], [k]], 'd_vel': [[0.0], [c]]}
    return system, k, c


def test_an_ill_conditioned_decomposition_falls_back_to_the_direct_solve():
    system, k, c = critically_damped()
    response = FrequencyResponse(**system)
    assert response.method == 'direct'
    assert 'ill-conditioned' in response.reason and response.eigenvector_condition > 1e6
    freq = np.geomspace(0.01, 100.0, 2000)
    s = 2j * np.pi * freq
    transmissibility = (c * s + k) / (s * s + c * s + k)          # closed form
    h = response(freq)
    np.testing.assert_allclose(h[:, 0, 0], transmissibility, rtol=1e-12)
    np.testing.assert_allclose(h[:, 1, 0], s * s * transmissibility, rtol=1e-9)
    # The guard matters: the forced modal sum of this system is far off.
    forced = FrequencyResponse(**system, method='modal')
    assert response_error(forced(freq)[:, :1], h[:, :1]) > 1e-6


def test_a_failed_accuracy_check_also_falls_back():
    """cond(V) alone may pass: a check tolerance no decomposition meets forces the solve."""
    model = build_model(load_preset('plausible'))
    response = FrequencyResponse.of_model(model, ['seat.acceleration'], tolerance=1e-20)
    assert response.method == 'direct' and 'check grid' in response.reason
    assert response.check_error is not None and response.check_error > 1e-20


@pytest.mark.parametrize('preset', ['paper', 'plausible'])
@pytest.mark.parametrize('output', ['head.displacement', 'seat.acceleration'])
def test_matches_scipy_freqresp(preset, output):
    """scipy.signal.freqresp on the SISO systems (A, B_d + A B_v, c, d_d + c B_v).

    scipy goes through zeros and poles found as polynomial roots, which for this 28-state
    model carries ~1e-8 of the peak on the occupant's channels (and loses up to 1e-3 on
    chassis channels, not compared): the tolerance is scipy's accuracy, not ours.
    """
    model = build_model(load_preset(preset))
    row = model.output_index(output)
    b_shift = model.B[:, :7] + model.A @ model.B[:, 7:]
    d_shift = model.C[row] @ model.B[:, 7:] + model.D[row, :7]
    freq = np.geomspace(0.1, 100.0, 300)
    h = FrequencyResponse.of_model(model, [output])(freq)[:, 0, :]
    for wheel in (0, 3, 6):
        with warnings.catch_warnings():
            warnings.simplefilter('ignore', signal.BadCoefficients)
            system = signal.StateSpace(model.A, b_shift[:, [wheel]], model.C[[row]],
                                       d_shift[[wheel]][None, :])
            _, expected = signal.freqresp(system, w=2 * np.pi * freq)
        assert response_error(h[:, wheel][:, None], expected[:, None]) <= 1e-7
