"""``afv-ride seat-opt`` through the CLI entry point: published numbers, hand formulas and
independent simulations as oracles.

* method 1: the paper's section 4.4.1 numbers and eq 17 typed out by hand (ERRATA 1);
* method 2: F of eqs 18-22 recomputed by hand at the returned point, below the paper's
  point F = 2.85e39 (ERRATA 10);
* the before/after figures of the invariant methods: the Fig. 2 equations integrated here
  with scipy's solve_ivp (DOP853) on the closed-form track, not the package's lsim path;
* comfort: the returned Kp, Cp run again through afv_dynamics.model.simulate on wheel
  inputs sampled here by hand; the travel is read from 'seat_travel.displacement'; the static
  sag (m_occupant + m_seat) g / Kp from the masses and g of plausible.yaml typed out here.
"""
import json
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from afv_ride.cli.main import main

V = 40.0 / 3.6               # m/s, the paper's 40 km/h
A, LAMBDA = 0.15, 4.0        # the paper's track: two waves A/2 (1 - cos), 0..0.15 m
PNG_MAGIC = b'\x89PNG\r\n\x1a\n'


def run_json(capsys, *argv):
    assert main(list(argv) + ['--json']) == 0
    return json.loads(capsys.readouterr().out)


def track(x):
    x = np.asarray(x, float)
    inside = (x >= 0) & (x <= 2 * LAMBDA)
    k = 2 * math.pi / LAMBDA
    return (np.where(inside, A / 2 * (1 - np.cos(k * x)), 0.0),
            np.where(inside, A / 2 * k * np.sin(k * x), 0.0))


def two_dof_seat_acceleration(point, t):
    """Fig. 2 by hand, base = the track applied directly (Ct = 0, as the paper):
    ms xs'' = -Ks (xs - xt) - Cs (xs' - xt')
    mt xt'' =  Ks (xs - xt) + Cs (xs' - xt') - Kt (xt - xr)
    """
    ms, mt, cs, ks, kt = (point[k] for k in ('ms', 'mt', 'Cs', 'Ks', 'Kt'))

    def rhs(time, y):
        xs, xt, vs, vt = y
        xr = float(track(V * time)[0])
        f = ks * (xs - xt) + cs * (vs - vt)
        return [vs, vt, -f / ms, (f - kt * (xt - xr)) / mt]

    sol = solve_ivp(rhs, (0.0, t[-1]), [0, 0, 0, 0], method='DOP853', t_eval=t,
                    rtol=1e-10, atol=1e-12, max_step=1e-3)
    xs, xt, vs, vt = sol.y
    xr = track(V * t)[0]
    return (ks * (xs - xt) + cs * (vs - vt) - kt * (xt - xr)) / mt


def figures(accel, fs):
    from afv_dynamics.comfort import apply_weighting
    aw = apply_weighting('Wk', accel, fs)
    return {'peak': float(np.abs(accel).max()), 'rms': float(np.sqrt(np.mean(accel ** 2))),
            'weighted_rms': float(np.sqrt(np.mean(aw ** 2)))}


def check_before_after(result, nominal_point, optimised_point):
    """The before/after block against the independently integrated 2-dof response.

    The package samples the base at 1 kHz and interpolates it linearly between samples
    (exact response to that piecewise-linear input); the ODE here sees the exact track. The
    interpolation error of the base is at most max|xr''| dt^2 / 8 ~ 2.8e-6 m, which Kt/mt
    turns into ~0.026 m/s^2 of seat acceleration, about 1e-3 of the ~30 m/s^2 peak: hence
    rel 2e-3 on every figure (the error is second order in dt), and 0.1 percentage points on
    the improvement, where most of it cancels."""
    block = result['before_after']
    rate = 1000.0
    t = np.arange(round((2 * LAMBDA / V + 3.0) * rate)) / rate
    expected = {}
    for key, point in (('nominal', nominal_point), ('optimised', optimised_point)):
        expected[key] = figures(two_dof_seat_acceleration(point, t), rate)
        for fig in ('peak', 'rms', 'weighted_rms'):
            assert block[key][fig] == pytest.approx(expected[key][fig], rel=2e-3), (key, fig)
    for fig in ('peak', 'rms', 'weighted_rms'):
        n, o = expected['nominal'][fig], expected['optimised'][fig]
        assert block['improvement_percent'][fig] == pytest.approx(100 * (n - o) / n, abs=0.1)
    assert result['improvement_percent'] == pytest.approx(
        block['improvement_percent']['weighted_rms'])
    assert result['road'] == 'paper-track' and result['speed_kmh'] == 40.0
    assert result['base'] == 'track' and result['preset'] is None   # the paper's 2-dof values
    assert 'seat_stiffness' not in result       # cushion values, not the seat (ERRATA 11)


NOMINAL = {'ms': 61.0, 'mt': 10.0, 'Cs': 2475.0, 'Ks': 49340.0, 'Kt': 90000.0}   # 3.3.1
#: plausible.yaml: occupant 4.17 + 15.0 + 5.5 + 36.0 kg, seat 10.0 kg, g = 9.81 m/s^2.
OCCUPANT, SEAT, G = 4.17 + 15.0 + 5.5 + 36.0, 10.0, 9.81


def test_method1_gives_the_papers_numbers_and_its_before_after(capsys, tmp_path):
    png = tmp_path / 'method1.png'
    result = run_json(capsys, 'seat-opt', '--method', 'invariant-closed-form', '--png', str(png))
    assert result['Ks'] == pytest.approx(10890.70, abs=0.005)      # section 4.4.1: 10891
    assert result['Cs'] == pytest.approx(806.94, abs=0.005)        # section 4.4.1: 806.94
    assert result['formula'] == 'corrected'
    check_before_after(result, NOMINAL, {**NOMINAL, 'Ks': result['Ks'], 'Cs': result['Cs']})
    assert png.read_bytes()[:8] == PNG_MAGIC and result['png'] == str(png)


def test_method1_as_printed(capsys):
    result = run_json(capsys, 'seat-opt', '--method', 'invariant-closed-form',
                      '--formula', 'as-printed')
    # eq 17 as printed, Cs = sqrt(Kt ms^3 mt (ms + 2 mt) / (ms mt)^4), by hand
    assert result['Cs'] == pytest.approx(math.sqrt(90000 * 61 ** 3 * 10 * 81 / 610 ** 4),
                                         rel=1e-12)
    assert result['Ks'] == pytest.approx(90000 * 61 * 10 / 71 ** 2, rel=1e-12)
    assert result['formulas']['corrected']['Cs'] == pytest.approx(806.94, abs=0.005)
    assert result['formula'] == 'as-printed'


def objective_by_hand(ms, mt, cs, ks, kt):
    """Eqs 18-22 with b_i = 1."""
    m = ms + mt
    y1 = cs ** 2 * kt + ks * (-kt * ms + ks * mt)
    y2 = cs ** 2 * kt * (ms + 2 * mt) + 2 * ks * mt * (-kt * ms + ks * mt)
    y3 = -2 * ks ** 2 * m * (-kt * ms * mt + ks * m ** 2) + cs ** 2 * kt * (
        -2 * ks * m ** 2 + kt * ms * m)
    y4 = -kt * ms * mt + ks * m ** 2
    return y1 ** 2 + y2 ** 2 + y3 ** 2 + y4 ** 2


def test_method2_beats_the_papers_point_and_reports_its_before_after(capsys, tmp_path):
    png = tmp_path / 'method2.png'
    result = run_json(capsys, 'seat-opt', '--method', 'invariant-ga', '--seed', '2',
                      '--png', str(png))
    assert {'ms', 'mt', 'Cs', 'Ks', 'Kt', 'objective'} <= set(result)
    point = {k: result[k] for k in ('ms', 'mt', 'Cs', 'Ks', 'Kt')}
    assert result['objective'] == pytest.approx(objective_by_hand(*point.values()), rel=1e-9)
    assert objective_by_hand(61, 8, 1980, 39473, 72000) == pytest.approx(2.85e39, rel=1e-2)
    assert result['objective'] < 2.85e39
    bounds = {'ms': (60, 62), 'mt': (8, 12), 'Cs': (1980, 2970), 'Ks': (39472, 59208),
              'Kt': (72000, 108000)}                                          # eq 23
    for k, (low, high) in bounds.items():
        assert low <= point[k] <= high, k
    check_before_after(result, NOMINAL, point)
    assert png.read_bytes()[:8] == PNG_MAGIC


def test_method1_on_the_floor_base_states_the_preset(capsys):
    result = run_json(capsys, 'seat-opt', '--method', 'invariant-closed-form',
                      '--base', 'floor', '--preset', 'plausible')
    block = result['before_after']
    assert result['base'] == 'floor' and result['preset'] == 'plausible'
    assert block['base_description']['seat_x_m'] == 0.0
    # the chassis filters the track: the seat on the floor sees far less than on the track
    track = run_json(capsys, 'seat-opt', '--method', 'invariant-closed-form')
    assert block['nominal']['peak'] < 0.5 * track['before_after']['nominal']['peak']


def comfort_run_by_hand(kp, cp, rate=500.0, settle=3.0):
    """14-dof run of the plausible preset with seat Kp, Cp on the paper track at 40 km/h,
    every wheel on the same ground lag_i = (x_1 - x_i)/V later: seat acceleration and travel."""
    from afv_dynamics.model import build_model, load_preset, simulate
    params = load_preset('plausible').with_seat(kp, cp)
    x = np.asarray(params.vehicle.wheel_positions)
    t = np.arange(0.0, (2 * LAMBDA + x[0] - x[-1]) / V + settle, 1.0 / rate)
    z, dz = track(V * t[:, None] - (x[0] - x)[None, :])
    res = simulate(build_model(params), t, z, V * dz)
    return res.output('seat.acceleration'), res.output('seat_travel.displacement')


def test_comfort_improves_on_nominal_within_the_travel_limit(capsys, tmp_path):
    png = tmp_path / 'comfort.png'
    limit = 0.02
    result = run_json(capsys, 'seat-opt', '--method', 'comfort', '--travel-limit', str(limit),
                      '--population', '4', '--generations', '3', '--seed', '3',
                      '--png', str(png))
    assert result['road'] == 'paper-track' and result['speed_kmh'] == 40.0
    assert result['preset'] == 'plausible'
    kp, cp = result['seat_stiffness'], result['seat_damping']
    assert (result['Kp'], result['Cp']) == (kp, cp)
    # headline Ks, Cs of comfort = the optimised seat suspension, not the cushion
    assert (result['Ks'], result['Cs']) == (kp, cp)
    assert (result['cushion_stiffness'], result['cushion_damping']) == (49340.0, 2475.0)
    assert (result['Kth'], result['Cth']) == (49340.0, 2475.0)          # plausible.yaml
    # default static sag limit 0.075 m of the seat suspension, by hand
    assert (OCCUPANT + SEAT) * G / kp <= 0.075 * (1 + 1e-12)
    assert result['static_sag_m']['seat_suspension'] == pytest.approx(
        (OCCUPANT + SEAT) * G / kp, rel=1e-12)
    assert result['nominal']['static_sag_m']['seat_suspension'] == pytest.approx(
        (OCCUPANT + SEAT) * G / 90000.0, rel=1e-12)
    accel, travel = comfort_run_by_hand(kp, cp)
    assert np.abs(travel).max() <= limit * (1 + 1e-6)
    # between the 500 Hz samples the continuous travel peak can only be marginally higher
    _, travel_fine = comfort_run_by_hand(kp, cp, rate=4000.0)
    assert np.abs(travel_fine).max() <= limit * 1.01
    nominal_accel, _ = comfort_run_by_hand(90000.0, 400.0)        # the preset's Kp, Cp
    opt, nom = figures(accel, 500.0), figures(nominal_accel, 500.0)
    assert result['objective'] == pytest.approx(opt['weighted_rms'], rel=1e-6)
    assert opt['weighted_rms'] < nom['weighted_rms']
    block = result['before_after']
    for fig in ('peak', 'rms', 'weighted_rms'):
        assert block['nominal'][fig] == pytest.approx(nom[fig], rel=1e-6), fig
        assert block['optimised'][fig] == pytest.approx(opt[fig], rel=1e-6), fig
    expected = 100 * (1 - opt['weighted_rms'] / nom['weighted_rms'])
    assert result['improvement_percent'] == pytest.approx(expected, abs=1e-4)
    assert result['improvement_percent'] > 0
    assert block['quantity'] == 'seat.acceleration' and block['preset'] == 'plausible'
    assert png.read_bytes()[:8] == PNG_MAGIC


@pytest.mark.parametrize('argv, field', [
    (['--method', 'invariant-ga', '--bound-ks', '50000,40000'], 'bounds.Ks'),
    (['--method', 'invariant-ga', '--bound-ms=-1,62'], 'bounds.ms'),
    (['--method', 'comfort', '--bound-seat-damping', '5000,50'], 'bounds.seat_damping'),
    (['--method', 'comfort', '--bound-seat-stiffness', '0,1000'], 'bounds.seat_stiffness'),
    (['--method', 'comfort', '--base', 'floor'], 'base'),
    (['--method', 'invariant-closed-form', '--ms=-61'], 'ms'),
    (['--method', 'invariant-closed-form', '--duration=-1'], 'duration'),
    (['--method', 'comfort', '--static-sag-limit=-0.01'], 'static_sag_limit'),
    (['--method', 'comfort', '--static-sag-limit', '0.075', '--bound-seat-stiffness',
      '5000,9000'], 'static_sag_limit'),                       # needs Kp >= 9243.6 N/m
])
def test_bad_input_exits_2_naming_the_field(capsys, argv, field):
    assert main(['seat-opt', *argv]) == 2
    err = capsys.readouterr().err
    assert field in err, err


def test_malformed_bounds_are_refused_by_the_parser(capsys):
    with pytest.raises(SystemExit) as done:
        main(['seat-opt', '--method', 'invariant-ga', '--bound-kt', '72000'])
    assert done.value.code == 2
    assert '--bound-kt' in capsys.readouterr().err


def test_pareto_front_of_comfort_against_seat_travel(capsys):
    """NSGA-II front: mutually non-dominated, a real trade-off, each point re-run by hand."""
    result = run_json(capsys, 'seat-opt', '--method', 'comfort', '--pareto',
                      '--population', '8', '--generations', '4', '--seed', '5')
    points = result['pareto']
    assert len(points) >= 2
    f = np.array([[p['weighted_rms'], p['travel']] for p in points])
    for i in range(len(f)):
        dominated = np.all(f <= f[i], axis=1) & np.any(f < f[i], axis=1)
        assert not dominated.any(), points[i]
    # sorted by travel: less travel costs comfort
    assert np.all(np.diff(f[:, 1]) >= 0) and np.all(np.diff(f[:, 0]) <= 1e-12)
    for p in (points[0], points[-1]):
        accel, travel = comfort_run_by_hand(p['seat_stiffness'], p['seat_damping'])
        assert np.abs(travel).max() == pytest.approx(p['travel'], rel=1e-6)
        assert figures(accel, 500.0)['weighted_rms'] == pytest.approx(p['weighted_rms'],
                                                                      rel=1e-6)


@pytest.mark.parametrize('limit', [0.1, 0.0])
def test_static_sag_limit_option_reaches_the_optimiser(capsys, limit):
    """--static-sag-limit 0.1: Kp >= (m_occ + m_seat) g / 0.1 = 6932.7 N/m by hand; 0 disables
    the limit and the optimum goes back below it, to the soft end of the default box."""
    result = run_json(capsys, 'seat-opt', '--method', 'comfort', '--static-sag-limit',
                      str(limit), '--population', '4', '--generations', '3', '--seed', '3')
    kp_min = (OCCUPANT + SEAT) * G / 0.1
    assert result['static_sag_limit_m'] == limit
    if limit:
        assert result['Ks'] >= kp_min * (1 - 1e-12)
        assert result['bounds_info']['seat_stiffness_lower_bound'] == 'static_sag_limit'
    else:
        assert result['Ks'] < kp_min
        assert result['bounds_info']['seat_stiffness_lower_bound'] == 'user'
    assert result['bounds_info']['user']['seat_stiffness'] == [5000.0, 200000.0]


def test_text_output_states_the_preset_or_that_none_is_used(capsys):
    assert main(['seat-opt', '--method', 'invariant-closed-form', '--base', 'track']) == 0
    out = capsys.readouterr().out
    assert 'preset: not used (track applied directly)' in out and 'preset None' not in out
    assert main(['seat-opt', '--method', 'invariant-closed-form', '--base', 'floor']) == 0
    assert 'preset: plausible' in capsys.readouterr().out


def test_comfort_text_output_names_the_seat_suspension_and_its_sag(capsys):
    assert main(['seat-opt', '--method', 'comfort', '--population', '4', '--generations', '3',
                 '--seed', '3']) == 0
    out = capsys.readouterr().out
    assert 'Ks = Kp N/m' in out and 'static sag m' in out
    assert 'Kp lower bound in force: static_sag_limit' in out


def test_help_says_what_ks_cs_mean_per_method(capsys):
    with pytest.raises(SystemExit):
        main(['seat-opt', '--help'])
    out = capsys.readouterr().out
    assert 'CUSHION' in out and 'SEAT SUSPENSION' in out and '--static-sag-limit' in out
