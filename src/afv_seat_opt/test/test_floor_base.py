"""The 2-dof base: the paper's track applied directly, or the 14-dof chassis floor under the seat.

Oracles: the quasi-static limit of a rigidly supported chassis (a least-squares line through
the seven wheel inputs, derived by hand below), the paper's closed-form track, and the
14-dof model's own seat response (the 2-dof model on the floor base is the same system once
the occupant is lumped; the argument is in the test's docstring).
"""
import dataclasses
import math

import numpy as np
import pytest

from afv_dynamics.model import build_model, load_preset, simulate
from afv_dynamics.model.params import SpringDamper
from afv_seat_opt.errors import SeatOptError
from afv_seat_opt.floor_base import BASES, floor_base, make_base, track_base
from afv_seat_opt.two_dof import SeatModel2Dof, paper_track_base

A, LAMBDA, CYCLES = 0.15, 4.0, 2          # the paper's track (section 3.2; ERRATA 5 form)
V = 40.0 / 3.6                            # m/s


def track_by_hand(x):
    """z(x) = A/2 (1 - cos(2 pi x / lambda)) on 0 <= x <= 2 lambda, and dz/dx."""
    x = np.asarray(x, float)
    inside = (x >= 0) & (x <= CYCLES * LAMBDA)
    k = 2 * math.pi / LAMBDA
    return (np.where(inside, A / 2 * (1 - np.cos(k * x)), 0.0),
            np.where(inside, A / 2 * k * np.sin(k * x), 0.0))


def wheel_inputs_by_hand(positions, t):
    """Wheel i is on the ground point x = V t - (x_1 - x_i) (ERRATA 3, 4): (N, 7) each."""
    ground = V * t[:, None] - (positions[0] - positions)[None, :]
    z, dz = track_by_hand(ground)
    return z, V * dz


def scaled(sd: SpringDamper, k: float, c: float) -> SpringDamper:
    return SpringDamper(sd.stiffness * k, sd.damping * c)


def stiff_chassis(params, seat_x):
    """Suspension and track pads 1e6 times stiffer (damping 1e3 times, so every damping
    ratio is unchanged and the now ~1000 times faster wheel/chassis modes still decay).
    """
    v = params.vehicle
    v = dataclasses.replace(v, seat_x=seat_x,
                            suspension=tuple(scaled(s, 1e6, 1e3) for s in v.suspension),
                            track=tuple(scaled(s, 1e6, 1e3) for s in v.track))
    return dataclasses.replace(params, vehicle=v)


def lumped_occupant(params):
    """The four occupant-internal elements 1e6 times stiffer (damping 1e3 times): the
    occupant moves as one rigid mass on the cushion Kth, Cth.
    """
    o = params.occupant
    rigid = {name: scaled(getattr(o, name), 1e6, 1e3) for name in (
        'head_neck', 'upper_lower_torso', 'upper_torso_thigh', 'lower_torso_thigh')}
    return dataclasses.replace(params, occupant=dataclasses.replace(o, **rigid))


@pytest.mark.parametrize('seat_x', [0.0, 1.0])
def test_stiff_chassis_floor_is_the_least_squares_line_through_the_wheel_inputs(seat_x):
    """Oracle by hand. With every wheel station rigid, the chassis line Y + x theta would have
    to pass through all seven inputs a_i at x_i; with equal, very stiff stations it settles
    where the strain energy sum_i k (Y + x_i theta - a_i)^2 is least (inertia and damping
    forces are negligible against them, and with the same impedance at every station the
    damping does not move the minimum), i.e. the least-squares line:
        theta = sum (x_i - xm)(a_i - am) / sum (x_i - xm)^2,  Y + Xp theta = am + theta (Xp - xm).
    That is the plain average am of the inputs only where Xp = xm; here sum x_i = -0.1 m, so
    even at Xp = 0 the floor is am - theta xm, and the test tells the two apart.
    Tolerances: the inertial deflection is (M |Y''|) / (7 k_station) ~ 1e4 * 23 / 2e12
    ~ 1e-7 m, so 1e-5 m (1e-4 of the 0.15 m swing) for the displacement. The velocity of the
    first-order-hold input is piecewise constant between samples and differs from the true
    velocity by up to max|a''| dt (a rigid path follows it), so that is the velocity bound,
    with max|a''| = A/2 (2 pi V / lambda)^2.
    """
    params = stiff_chassis(load_preset('plausible'), seat_x)
    rate = 1000.0
    base = floor_base(params, 'paper-track', 40.0, rate=rate)
    x = np.asarray(params.vehicle.wheel_positions)
    a, da = wheel_inputs_by_hand(x, base.t)
    xm = x.mean()
    assert abs(x.sum() + 0.1) < 1e-12

    def line_at_seat(values):
        mean = values.mean(axis=1)
        theta = ((x - xm) * (values - mean[:, None])).sum(axis=1) / ((x - xm) ** 2).sum()
        return mean + theta * (seat_x - xm)

    tol = 1e-5
    assert np.abs(base.displacement - line_at_seat(a)).max() < tol
    assert np.abs(base.displacement - a.mean(axis=1)).max() > 10 * tol   # not the plain mean
    accel_max = A / 2 * (2 * math.pi * V / LAMBDA) ** 2
    assert np.abs(base.velocity - line_at_seat(da)).max() < accel_max / rate
    assert base.kind == 'floor' and base.info['seat_x_m'] == seat_x


def _fourteen_dof_seat(params, rate):
    """14-dof run on hand-sampled wheel inputs: (t, seat acceleration, floor displacement)."""
    x = np.asarray(params.vehicle.wheel_positions)
    duration = (CYCLES * LAMBDA + x[0] - x[-1]) / V + 3.0
    t = np.arange(round(duration * rate)) / rate
    a, da = wheel_inputs_by_hand(x, t)
    res = simulate(build_model(params), t, a, da)
    return t, res.output('seat.acceleration'), res.output('floor.displacement')


def _two_dof_vs_14dof(params, rate):
    base = floor_base(params, 'paper-track', 40.0, rate=rate)
    t, seat14, floor14 = _fourteen_dof_seat(params, rate)
    np.testing.assert_allclose(base.t, t)
    np.testing.assert_allclose(base.displacement, floor14, atol=1e-12)
    model = SeatModel2Dof.from_composite(params, include_seat_damping=True)
    seat2 = model.simulate(base.t, base.displacement, base.velocity)['seat.acceleration']
    return np.abs(seat2 - seat14).max(), np.abs(seat14).max()


def test_two_dof_on_the_floor_is_the_14dof_seat_when_the_occupant_is_lumped():
    """Why they agree: the seat mass mp is joined to the rest of the 14-dof model only by
    Kp, Cp to the floor point Y + Xp theta and by Kth, Cth to the thigh/pelvis. Given the
    floor motion, the seat-and-occupant equations are closed, and the seat's reaction on the
    chassis is already inside that floor motion (so no feedback is lost). With the occupant
    rigid they are exactly the Fig. 2 equations with ms = total occupant mass, mt = mp,
    Ks = Kth, Cs = Cth, Kt = Kp and Ct = Cp (the seat damper, which the paper drops, must be
    kept here). What remains is that the 2-dof run sees the floor only at the samples and
    interpolates it linearly, an O(dt^2) error: the tolerance is 2e-3 of the peak seat
    acceleration at 1 kHz, and halving dt must quarter the difference (a residual from an
    imperfectly rigid occupant would not shrink with dt). With the real, flexible occupant the
    difference is an order of magnitude larger: the lumping is what the agreement needs.
    """
    params = lumped_occupant(load_preset('plausible'))
    err_1k, peak = _two_dof_vs_14dof(params, 1000.0)
    err_2k, _ = _two_dof_vs_14dof(params, 2000.0)
    assert err_1k < 2e-3 * peak
    assert 0.15 < err_2k / err_1k < 0.35            # second order in dt
    err_flexible, _ = _two_dof_vs_14dof(load_preset('plausible'), 1000.0)
    assert err_flexible > 10 * err_1k


def test_track_base_is_the_papers_closed_form_track():
    base = track_base('paper-track', 40.0, rate=1000.0)
    z, dz = track_by_hand(V * base.t)
    np.testing.assert_allclose(base.displacement, z, atol=1e-12)
    np.testing.assert_allclose(base.velocity, V * dz, atol=1e-12)
    zp, _ = paper_track_base(base.t, 40.0)
    np.testing.assert_allclose(base.displacement, zp, atol=1e-12)
    # the crossing (8 m at 11.1 m/s) plus 3 s of settling
    assert base.t.size / base.rate == pytest.approx(8.0 / V + 3.0, abs=1.5e-3)
    assert base.info['preset'] is None and base.kind == 'track'


def test_random_road_is_faded_in_from_rest():
    """Half-cosine fade-in over 1 s, the raw profile after it (velocity consistently)."""
    from afv_terrain.profiles import make_profile
    speed = 30.0 / 3.6
    base = track_base('iso8608', 30.0, duration=4.0, rate=500.0,
                      road_options={'road_class': 'D'})
    road = make_profile('iso8608', road_class='D')
    z = road.elevation(speed * base.t)
    w = np.where(base.t < 1.0, 0.5 * (1 - np.cos(np.pi * np.minimum(base.t, 1.0))), 1.0)
    assert base.t.size == 2000 and base.info['fade_in_s'] == 1.0
    np.testing.assert_allclose(base.displacement, w * z, atol=1e-12)
    assert base.displacement[0] == 0.0 and abs(z[0]) > 1e-3      # the step it avoids
    np.testing.assert_allclose(np.gradient(base.displacement, base.t)[5:-5],
                               base.velocity[5:-5], atol=0.02 * np.abs(base.velocity).max())
    floor = floor_base('plausible', 'iso8608', 30.0, duration=4.0, rate=500.0,
                       road_options={'road_class': 'D'})
    assert floor.info['fade_in_s'] == 1.0 and np.abs(floor.displacement).max() > 1e-3


def test_floor_base_filters_the_track():
    """The chassis suspension and pads cut the 0.15 m track swing seen at the floor."""
    floor = make_base('floor', 'plausible', 'paper-track', 40.0)
    track = make_base('track', 'plausible', 'paper-track', 40.0)
    assert np.ptp(track.displacement) == pytest.approx(A, rel=1e-6)
    assert np.ptp(floor.displacement) < 0.8 * A


@pytest.mark.parametrize('kwargs, field', [
    ({'base': 'ground'}, 'base'), ({'road': 'moon'}, 'road'),
    ({'duration': -1.0}, 'duration'), ({'speed_kmh': 0.0}, 'speed_kmh'),
    ({'rate': float('nan')}, 'rate'),
])
def test_bad_base_requests_name_the_field(kwargs, field):
    with pytest.raises(SeatOptError, match=field):
        make_base(**{'base': 'floor', **kwargs})


def test_request_carries_the_base():
    from afv_interfaces.specs import SpecError
    from afv_seat_opt.settings import parse_request
    req = parse_request({'method': 'invariant-closed-form', 'base': 'floor'})
    assert req.base == 'floor' and req.preset == 'plausible'
    assert req.road == 'paper-track'
    assert set(BASES) == {'track', 'floor'}
    with pytest.raises(SpecError, match='base'):
        parse_request({'method': 'invariant-closed-form', 'base': 'ground'})
    # the comfort method runs the 14-dof model itself: it has no base to set
    with pytest.raises(SpecError, match="unknown setting.*'base'"):
        parse_request({'method': 'comfort', 'base': 'floor'})
