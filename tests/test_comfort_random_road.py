"""Comfort on a random road: the optimiser's frequency-domain figures vs a time-domain run.

The seat optimiser evaluates ISO 8608 roads in the frequency domain (output PSD =
|sum_i H_i e^{-j w lag_i}|^2 times the road PSD). Independently, here: an ISO 8608
class-C road synthesised along the ground (afv_terrain), sampled under the seven wheels,
stepped through the 14-dof model in the time domain, Wk-weighted by the ISO filter.
"""
import numpy as np
import pytest

from afv_dynamics.comfort import apply_weighting
from afv_dynamics.model import build_model, load_preset, simulate
from afv_seat_opt.comfort_opt import ComfortProblem
from afv_terrain.profiles import make_profile
from afv_terrain.wheels import sample_wheel_inputs

SPEED_KMH, RATE, DURATION, SETTLE = 40.0, 1000.0, 240.0, 10.0


def time_domain(seed):
    params = load_preset('plausible')
    speed = SPEED_KMH / 3.6
    road = make_profile('iso8608', road_class='C', seed=seed, length=speed * DURATION + 50.0)
    inputs = sample_wheel_inputs(road, params.vehicle.wheel_positions, speed, DURATION, RATE)
    res = simulate(build_model(params), inputs.time, inputs.displacement, inputs.velocity)
    keep = inputs.time > SETTLE
    weighted = apply_weighting('Wk', res.output('seat.acceleration'), RATE)[keep]
    return np.sqrt(np.mean(weighted ** 2)), np.std(res.output('seat_travel.displacement')[keep])


def test_frequency_domain_comfort_matches_a_time_domain_run():
    problem = ComfortProblem(road='iso8608', road_class='C', speeds_kmh=(SPEED_KMH,))
    figures = problem.evaluate({'seat_stiffness': 90000.0, 'seat_damping': 400.0})
    runs = np.array([time_domain(seed) for seed in (1, 2)])
    aw_time, travel_sigma = runs.mean(axis=0)
    # Two 230 s realisations: the r.m.s. estimates scatter by about a per cent.
    assert figures['weighted_rms_m_s2'] == pytest.approx(aw_time, rel=0.03)
    assert figures['travel'] == pytest.approx(3 * travel_sigma, rel=0.04)   # 3 sigma
