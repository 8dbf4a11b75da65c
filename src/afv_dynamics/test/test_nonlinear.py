"""The non-linear model (contact, stops) and the validity figures of the linear one.

Oracles: the total weight of the masses (static loads), the linear batch stepper (where the
non-linear model must be linear), an independent scipy ``solve_ivp`` solution with contact
and stop events (``nonlinear_oracle.py``), an energy balance computed here from the states
with the force laws written out, and a time-domain Monte Carlo run (the r.m.s. figures of
the frequency domain). No timing here: speed lives in bench/bench_stepper.py.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from nonlinear_oracle import Oracle
from scipy.special import ndtr

from afv_dynamics.model import build_model, load_preset
from afv_dynamics.model.assembly import WHEEL0
from afv_dynamics.model.nonlinear import simulate_nonlinear
from afv_dynamics.model.params import NO_STOP, StopParams, params_from_dict
from afv_dynamics.model.stepper import simulate
from afv_dynamics.model.validity import (
    random_road_validity,
    static_wheel_loads,
    station_series,
    validity_figures,
)
from afv_terrain.profiles import make_profile
from afv_terrain.profiles.iso8608 import Iso8608Road, displacement_psd
from afv_terrain.profiles.obstacles import HalfRound
from afv_terrain.wheels import sample_wheel_inputs, speed_from_kmh

PRESETS = ('paper', 'plausible')


def _without_stops(params):
    return dataclasses.replace(params, vehicle=dataclasses.replace(
        params.vehicle, bump_stop=NO_STOP, rebound_stop=NO_STOP))


def _with_stops(params, bump: float, rebound: float):
    stop = params.vehicle.bump_stop
    return dataclasses.replace(params, vehicle=dataclasses.replace(
        params.vehicle, bump_stop=dataclasses.replace(stop, clearance=bump),
        rebound_stop=dataclasses.replace(stop, clearance=rebound)))


def _paper_track(params, speed_kmh=40.0, duration=6.0, rate=1000.0, amplitude=0.15):
    profile = make_profile('paper-track', amplitude=amplitude)
    return sample_wheel_inputs(profile, params.vehicle.wheel_positions,
                               speed_from_kmh(speed_kmh), duration, rate)


@pytest.mark.parametrize('preset', PRESETS)
def test_static_loads_carry_the_whole_weight(preset):
    params = load_preset(preset)
    o, v = params.occupant, params.vehicle
    weight = v.gravity * (o.total_mass + v.seat_mass + v.chassis_mass + sum(v.wheel_masses))
    loads = static_wheel_loads(params)
    assert loads.sum() == pytest.approx(weight, rel=1e-12)
    assert np.all(loads > 0)
    # Statically indeterminate: the stiffness solution, not weight / 7 (the c.g. is not at
    # the wheels' centroid, so the front wheels carry more).
    assert np.ptp(loads) > 100.0
    assert loads[0] > loads[-1]


@pytest.mark.parametrize('preset', PRESETS)
@pytest.mark.parametrize('batch', [True, False])
def test_linear_where_no_wheel_lifts(preset, batch):
    params = _without_stops(load_preset(preset))
    model = build_model(params)
    w = _paper_track(params, speed_kmh=20.0, amplitude=0.005, duration=4.0)
    linear = simulate(model, w.time, w.displacement, w.velocity)
    _, load = station_series(model, linear.states, np.hstack([w.displacement, w.velocity]))
    assert (static_wheel_loads(params) + load).min() > 0.0        # no wheel lifts
    result = simulate_nonlinear(model, w.time, w.displacement, w.velocity, batch=batch)
    scale = np.abs(linear.outputs).max(axis=0)
    scale[scale == 0] = 1.0
    assert np.max(np.abs(result.outputs - linear.outputs) / scale) < 1e-9
    assert result.stats.stepped == (0 if batch else len(w) - 1)


def _half_round_case(params, height, speed_kmh, rate):
    speed = speed_from_kmh(speed_kmh)
    start = 1.0
    profile = HalfRound(height, start)
    positions = np.asarray(params.vehicle.wheel_positions)
    offsets = positions[0] - positions

    def road(t):
        x = speed * np.asarray(t, dtype=float)[..., None] - offsets
        return profile.elevation(x), speed * profile.slope(x)

    duration = (start + 2 * height + offsets[-1]) / speed + 1.5
    breaks = [(start + off) / speed for off in offsets] + [
        (start + 2 * height + off) / speed for off in offsets]
    t = np.arange(int(duration * rate) + 1) / rate
    return t, road, breaks


@pytest.mark.parametrize('case', [('plausible', 0.2, 30.0, 0.20, 0.10),
                                  ('plausible', 0.1, 40.0, 0.04, 0.03),
                                  ('paper', 0.1, 20.0, 0.20, 0.10)])
def test_half_round_against_solve_ivp(case):
    """Peak seat acceleration at the 1 kHz instants. The stepper places each contact
    switch at the end of its step (error O(dt^1.5..2): measured 0.9 %, 0.4 %, 0.12 %,
    0.03 % at 1, 2, 4, 8 kHz on the paper case), so it runs at 8 kHz here.
    """
    preset, height, speed_kmh, bump, rebound = case
    params = _with_stops(load_preset(preset), bump, rebound)
    model = build_model(params)
    t, road, breaks = _half_round_case(params, height, speed_kmh, 1000.0)
    fine_t, _, _ = _half_round_case(params, height, speed_kmh, 8000.0)
    a, da = road(fine_t)
    result = simulate_nonlinear(model, fine_t, a, da, velocity_input='eliminated')
    oracle = Oracle(model, lambda s: tuple(r[0] for r in road(np.array([s]))), breaks)
    states = oracle.solve(t)
    seat = result.output('seat.acceleration')[::8]
    assert seat.size == t.size
    seat_ref = oracle.seat_acceleration(model, states)
    peak, peak_ref = np.abs(seat).max(), np.abs(seat_ref).max()
    assert peak == pytest.approx(peak_ref, rel=1e-3)
    kinds = {kind for kind, _, _ in oracle.events_seen}
    assert 'pad' in kinds                                  # wheels left the ground
    assert (result.wheel_load == 0.0).any()
    if bump < 0.1:
        assert {'bump', 'rebound'} & kinds                 # and the stops were reached


def test_jounce_and_rebound_damping_against_solve_ivp():
    """Separate jounce (0.5 C) and rebound (2 C) damping on the paper track (plausible, 40
    km/h, wheels lifting): peak seat acceleration against the independent solution, and
    different from the symmetric damper's.
    """
    base = load_preset('plausible')
    c = base.vehicle.suspension[0].damping
    params = dataclasses.replace(base, vehicle=dataclasses.replace(
        base.vehicle, jounce_damping=(0.5 * c,) * 7, rebound_damping=(2.0 * c,) * 7))
    model = build_model(params)
    w = _paper_track(params, duration=3.0, rate=8000.0)
    result = simulate_nonlinear(model, w.time, w.displacement, w.velocity)
    profile = make_profile('paper-track')
    speed = speed_from_kmh(40.0)
    offsets = params.vehicle.wheel_positions[0] - np.asarray(params.vehicle.wheel_positions)

    def road(s):
        x = speed * s - offsets
        return profile.elevation(x), speed * profile.slope(x)

    t = w.time[::8]
    oracle = Oracle(model, road)
    seat_ref = oracle.seat_acceleration(model, oracle.solve(t))
    seat = result.output('seat.acceleration')[::8]
    assert np.abs(seat).max() == pytest.approx(np.abs(seat_ref).max(), rel=1e-3)
    symmetric = simulate_nonlinear(build_model(base), w.time, w.displacement, w.velocity)
    assert np.abs(symmetric.output('seat.acceleration')).max() != pytest.approx(
        np.abs(seat).max(), rel=1e-2)
    assert np.abs(result.suspension_force).max() > 0


def _energy_terms(model, params, result, u):
    """Work of the road, change of stored energy, dissipation: from the states alone."""
    mech = model.mechanics
    v = params.vehicle
    t = result.t
    x = result.states
    q, qd = x[:, 0::2], x[:, 1::2]
    w = WHEEL0 + np.arange(7)
    kw = np.array([e.stiffness for e in v.track])
    cw = np.array([e.damping for e in v.track])
    k = mech.stiffness.copy()
    c = mech.damping.copy()
    k[w, w] -= kw
    c[w, w] -= cw
    static = static_wheel_loads(params)
    a, da = u[:, :7], u[:, 7:]
    pad = np.maximum(0.0, static + kw * (a - q[:, w]) + cw * (da - qd[:, w]))
    travel = result.travel
    stored = (0.5 * np.einsum('ni,ij,nj->n', qd, mech.mass, qd)
              + 0.5 * np.einsum('ni,ij,nj->n', q, k, q) + q[:, w] @ static
              + v.bump_stop.energy(travel - v.bump_stop.clearance).sum(axis=1)
              + v.rebound_stop.energy(-travel - v.rebound_stop.clearance).sum(axis=1))
    dissipated = np.einsum('ni,ij,nj->n', qd, c, qd)
    road_power = (pad * da).sum(axis=1)
    pad_power = (pad * (da - qd[:, w])).sum(axis=1)

    def integral(f):
        return np.trapezoid(f, t)

    return (integral(road_power), stored[-1] - stored[0], integral(dissipated),
            integral(pad_power))


def test_energy_balance():
    params = _with_stops(load_preset('plausible'), 0.06, 0.05)
    model = build_model(params)
    w = _paper_track(params, rate=20000.0, duration=4.0)
    u = np.hstack([w.displacement, w.velocity])
    result = simulate_nonlinear(model, w.time, w.displacement, w.velocity)
    assert (result.wheel_load == 0.0).any() and np.abs(result.suspension_force).max() > 0
    work, stored, dissipated, pads = _energy_terms(model, params, result, u)
    # Work of the road = what the pads absorbed (their stored + dissipated energy) + the
    # change of the masses' stored energy (kinetic, springs, stops, gravity) + dissipation.
    error = work - (pads + stored + dissipated)
    assert abs(error) < 1e-6 * abs(work)


def test_validity_figures_of_the_linear_model_on_the_paper_track():
    """The issue's figures: -36 kN dynamic pad force on the plausible preset, in ~2.7 %."""
    params = load_preset('plausible')
    model = build_model(params)
    w = _paper_track(params)
    u = np.hstack([w.displacement, w.velocity])
    result = simulate(model, w.time, w.displacement, w.velocity)
    travel, load = station_series(model, result.states, u)
    # Oracle: the pad force written out from the wheel's own states.
    q, qd = result.states[:, 2 * WHEEL0::2], result.states[:, 2 * WHEEL0 + 1::2]
    kw, cw = 4.5e6, 5793.0
    assert np.allclose(load, kw * (w.displacement - q) + cw * (w.velocity - qd), rtol=0,
                       atol=1e-6)
    chassis = result.output('chassis_bounce.displacement')[:, None] + np.outer(
        result.output('chassis_pitch.displacement'), params.vehicle.wheel_positions)
    assert np.allclose(travel, q - chassis, atol=1e-12)          # jounce: wheel up vs hull
    figures = validity_figures(w.time, travel, static_wheel_loads(params) + load, params)
    assert load.min() == pytest.approx(-36.35e3, rel=2e-3)
    lifted = (static_wheel_loads(params) + load <= 0).mean(axis=0)
    assert [s['lift_off_fraction'] for s in figures['stations']] == pytest.approx(lifted)
    assert figures['warning_count'] > 0
    first = figures['warnings'][0]
    assert first['kind'] == 'lift-off' and first['duration_s'] > 0
    station1 = next(e for e in figures['warning_summary']
                    if e['kind'] == 'lift-off' and e['station'] == 1)
    assert station1['total_duration_s'] == pytest.approx(lifted[0] * w.time.size * 1e-3)


def test_random_road_rms_and_lift_off_probability_against_monte_carlo():
    params = load_preset('plausible')
    model = build_model(params)
    speed = speed_from_kmh(30.0)
    road = Iso8608Road('E', seed=3, length=2000.0)
    rate = 400.0
    inputs = sample_wheel_inputs(road, params.vehicle.wheel_positions, speed, 1200.0, rate)
    result = simulate(model, inputs.time, inputs.displacement, inputs.velocity)
    u = np.hstack([inputs.displacement, inputs.velocity])
    travel, load = station_series(model, result.states, u)
    keep = inputs.time > 30.0                                     # past the start transient
    n1, n2 = 0.011, 2.83
    freq = np.geomspace(n1 * speed, n2 * speed, 4000)
    psd = displacement_psd(freq / speed, road.road_class.displacement_psd_n0) / speed
    figures = random_road_validity(model, freq, psd, speed)
    rms_travel = np.array([s['rms_travel_m'] for s in figures['stations']])
    rms_load = np.array([s['rms_load_n'] for s in figures['stations']])
    assert travel[keep].std(axis=0) == pytest.approx(rms_travel, rel=0.05)
    assert load[keep].std(axis=0) == pytest.approx(rms_load, rel=0.05)
    static = static_wheel_loads(params)
    expected = ndtr(-static / rms_load)
    observed = (static + load[keep] < 0).mean(axis=0)
    assert expected.max() > 0.005                                 # a road that lifts wheels
    assert observed == pytest.approx(expected, rel=0.3, abs=2e-3)
    assert figures['max_lift_off_probability'] == pytest.approx(expected.max())


def test_stop_parameters_are_optional_and_checked(tmp_path):
    import yaml

    from afv_dynamics.model.params import ParameterFileError, preset_path
    tree = yaml.safe_load(preset_path('plausible').read_text())
    del tree['vehicle']['wheels']['bump_stop']
    params = params_from_dict(tree)
    assert params.vehicle.bump_stop == NO_STOP
    assert isinstance(params.vehicle.rebound_stop, StopParams)
    tree['vehicle']['wheels']['rebound_stop']['clearance'] = -0.1
    with pytest.raises(ParameterFileError, match='rebound_stop.clearance'):
        params_from_dict(tree)
