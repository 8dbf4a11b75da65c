"""The lifted batch propagator against the reference recursion and scipy.signal.lsim.

Oracles: :func:`afv_dynamics.model.stepper.propagate` (the sequential FOH recursion,
a second implementation of the same arithmetic) and ``scipy.signal.lsim`` with
``interp=True`` (an independent implementation of the same FOH discretisation).
No timing here: speed lives in bench/bench_stepper.py.
"""
from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from afv_dynamics.model import build_model, load_preset
from afv_dynamics.model.batch import (
    BatchInputError,
    LiftedPropagator,
    propagate_fast,
    simulate_outputs_fast,
)
from afv_dynamics.model.stepper import discretise_foh, propagate

PRESETS = ('paper', 'plausible')
DT = 1e-3


@pytest.fixture(scope='module', params=PRESETS)
def case(request):
    model = build_model(load_preset(request.param))
    return model, discretise_foh(model.A, model.B, DT)


def _record(n_samples: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    u = 0.01 * rng.standard_normal((n_samples, 14))
    x0 = 0.01 * rng.standard_normal(28)
    return u, x0


def _assert_close(x: np.ndarray, ref: np.ndarray, rel_all: float, rel_column: float) -> None:
    assert x.shape == ref.shape
    scale = np.max(np.abs(ref))
    assert np.max(np.abs(x - ref)) <= rel_all * scale
    col_scale = np.max(np.abs(ref), axis=0)
    col_scale[col_scale == 0.0] = scale
    assert np.max(np.abs(x - ref) / col_scale) <= rel_column


# N = 1 (no step), 2 (one step), around the block length (16) and the chunk (4096),
# not multiples of either.
@pytest.mark.parametrize('n_samples', [1, 2, 3, 15, 16, 17, 33, 1000, 4096, 4097, 4113, 20011])
def test_agrees_with_reference_recursion(case, n_samples):
    _, disc = case
    u, x0 = _record(n_samples, seed=n_samples)
    _assert_close(propagate_fast(disc, u, x0), propagate(disc, u, x0), 1e-12, 1e-11)


@pytest.mark.parametrize('block, chunk', [(1, 1), (1, 7), (3, 10), (7, 100), (64, 64),
                                          (32, 50000)])
def test_any_block_and_chunk_length(case, block, chunk):
    _, disc = case
    u, x0 = _record(3001, seed=block * 1000 + chunk)
    _assert_close(propagate_fast(disc, u, x0, block=block, chunk=chunk),
                  propagate(disc, u, x0), 1e-12, 1e-11)


def test_free_response_from_initial_state_only(case):
    _, disc = case
    u = np.zeros((5000, 14))
    x0 = np.random.default_rng(7).standard_normal(28)
    _assert_close(propagate_fast(disc, u, x0), propagate(disc, u, x0), 1e-12, 1e-11)


def test_long_record(case):
    """2e5 steps (200 s at 1 kHz): the slow poles of 'paper' (|lambda| ~ 1 - 5e-5) matter."""
    _, disc = case
    u, x0 = _record(200_001, seed=3)
    _assert_close(propagate_fast(disc, u, x0), propagate(disc, u, x0), 1e-12, 1e-11)


def test_million_steps_paper():
    model = build_model(load_preset('paper'))
    disc = discretise_foh(model.A, model.B, DT)
    u, x0 = _record(1_000_000, seed=11)
    _assert_close(propagate_fast(disc, u, x0), propagate(disc, u, x0), 1e-12, 1e-11)


@pytest.mark.parametrize('n_samples', [1, 2, 4097, 9001])
def test_outputs_without_states(case, n_samples):
    model, disc = case
    u, x0 = _record(n_samples, seed=5)
    ref = propagate(disc, u, x0) @ model.C.T + u @ model.D.T
    _assert_close(simulate_outputs_fast(disc, u, x0, model.C, model.D), ref, 1e-12, 1e-11)
    seat = model.output_indices(['seat.acceleration'])
    y = simulate_outputs_fast(disc, u, x0, model.C[seat], model.D[seat])
    _assert_close(y, ref[:, seat], 1e-12, 1e-12)


def test_agrees_with_lsim_first_order_hold(case):
    """scipy.signal.lsim(interp=True): its own expm of the same FOH block matrix."""
    model, disc = case
    n_samples = 3000
    t = DT * np.arange(n_samples)
    # A smooth, wheel-lagged input (displacement and its rate) plus a non-zero start.
    lag = np.linspace(0.0, 0.5, 7)
    phase = 2.0 * np.pi * 3.0 * (t[:, None] - lag[None, :])
    u = np.hstack([0.05 * np.sin(phase), 0.05 * 2.0 * np.pi * 3.0 * np.cos(phase)])
    x0 = 1e-3 * np.random.default_rng(2).standard_normal(28)
    _, y_ref, x_ref = signal.lsim((model.A, model.B, model.C, model.D), u, t, X0=x0,
                                  interp=True)
    x = propagate_fast(disc, u, x0)
    _assert_close(x, x_ref, 1e-10, 1e-9)
    y = simulate_outputs_fast(disc, u, x0, model.C, model.D)
    assert np.max(np.abs(y - y_ref)) <= 1e-10 * np.max(np.abs(y_ref))


def test_propagator_is_reusable(case):
    _, disc = case
    prop = LiftedPropagator(disc)
    for seed in (1, 2):
        u, x0 = _record(777, seed)
        _assert_close(prop.propagate(u, x0), propagate(disc, u, x0), 1e-12, 1e-11)


@pytest.mark.parametrize('u_shape, x0_shape', [((10, 13), (28,)), ((0, 14), (28,)),
                                               ((10,), (28,)), ((10, 14), (27,))])
def test_bad_shapes_named(case, u_shape, x0_shape):
    _, disc = case
    with pytest.raises(BatchInputError, match='u:|x0:'):
        propagate_fast(disc, np.zeros(u_shape), np.zeros(x0_shape))


def test_bad_block_named(case):
    _, disc = case
    with pytest.raises(ValueError, match='block'):
        LiftedPropagator(disc, block=0)
