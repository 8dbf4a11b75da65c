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
import contextlib
import io
import json
import math
import re
import sys

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from afv_ride.cli.main import build_parser, main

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
    return {'peak_m_s2': float(np.abs(accel).max()),
            'rms_m_s2': float(np.sqrt(np.mean(accel ** 2))),
            'weighted_rms_m_s2': float(np.sqrt(np.mean(aw ** 2)))}


def check_before_after(result, nominal_point, optimised_point):
    """The before/after block against the independently integrated 2-dof response.

    The package samples the base at 1 kHz and interpolates it linearly between samples
    (exact response to that piecewise-linear input); the ODE here sees the exact track. The
    interpolation error of the base is at most max|xr''| dt^2 / 8 ~ 2.8e-6 m, which Kt/mt
    turns into ~0.026 m/s^2 of seat acceleration, about 1e-3 of the ~30 m/s^2 peak: hence
    rel 2e-3 on every figure (the error is second order in dt), and 0.1 percentage points on
    the improvement, where most of it cancels.
    """
    block = result['before_after']
    rate = 1000.0
    t = np.arange(round((2 * LAMBDA / V + 3.0) * rate)) / rate
    expected = {}
    for key, point in (('nominal', nominal_point), ('optimised', optimised_point)):
        expected[key] = figures(two_dof_seat_acceleration(point, t), rate)
        for fig in ('peak_m_s2', 'rms_m_s2', 'weighted_rms_m_s2'):
            assert block[key][fig] == pytest.approx(expected[key][fig], rel=2e-3), (key, fig)
    for fig in ('peak_m_s2', 'rms_m_s2', 'weighted_rms_m_s2'):
        n, o = expected['nominal'][fig], expected['optimised'][fig]
        assert block['improvement_percent'][fig] == pytest.approx(100 * (n - o) / n, abs=0.1)
    assert result['improvement_percent'] == pytest.approx(
        block['improvement_percent']['weighted_rms_m_s2'])
    assert result['road'] == 'paper-track' and result['speed_kmh'] == 40.0
    assert result['base'] == 'track' and result['preset'] is None   # the paper's 2-dof values
    assert 'seat_stiffness' not in result       # cushion values, not the seat (ERRATA 11)


NOMINAL = {'ms': 61.0, 'mt': 10.0, 'Cs': 2475.0, 'Ks': 49340.0, 'Kt': 90000.0}   # 3.3.1
#: plausible.yaml: occupant 4.17 + 15.0 + 5.5 + 36.0 kg, seat 10.0 kg, g = 9.81 m/s^2.
OCCUPANT, SEAT, G = 4.17 + 15.0 + 5.5 + 36.0, 10.0, 9.81


def test_method1_gives_the_papers_numbers_and_its_before_after(capsys, tmp_path):
    png = tmp_path / 'method1.png'
    result = run_json(capsys, 'seat-opt', 'invariant-closed-form', '--png', str(png))
    assert result['Ks'] == pytest.approx(10890.70, abs=0.005)      # section 4.4.1: 10891
    assert result['Cs'] == pytest.approx(806.94, abs=0.005)        # section 4.4.1: 806.94
    assert result['formula'] == 'corrected'
    check_before_after(result, NOMINAL, {**NOMINAL, 'Ks': result['Ks'], 'Cs': result['Cs']})
    assert png.read_bytes()[:8] == PNG_MAGIC and result['png'] == str(png)


def test_method1_as_printed(capsys):
    result = run_json(capsys, 'seat-opt', 'invariant-closed-form',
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
    result = run_json(capsys, 'seat-opt', 'invariant-ga', '--seed', '2',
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
    result = run_json(capsys, 'seat-opt', 'invariant-closed-form',
                      '--base', 'floor', '--preset', 'plausible')
    block = result['before_after']
    assert result['base'] == 'floor' and result['preset'] == 'plausible'
    assert block['base_description']['seat_x_m'] == 0.0
    # the chassis filters the track: the seat on the floor sees far less than on the track
    track = run_json(capsys, 'seat-opt', 'invariant-closed-form')
    assert block['nominal']['peak_m_s2'] < 0.5 * track['before_after']['nominal']['peak_m_s2']


def comfort_run_by_hand(kp, cp, rate=500.0, settle=3.0):
    """14-dof run of the plausible preset with seat Kp, Cp on the paper track at 40 km/h,
    every wheel on the same ground lag_i = (x_1 - x_i)/V later: seat acceleration and travel.
    """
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
    result = run_json(capsys, 'seat-opt', 'comfort', '--travel-limit-m', str(limit),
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
    assert result['objective'] == pytest.approx(opt['weighted_rms_m_s2'], rel=1e-6)
    assert opt['weighted_rms_m_s2'] < nom['weighted_rms_m_s2']
    block = result['before_after']
    for fig in ('peak_m_s2', 'rms_m_s2', 'weighted_rms_m_s2'):
        assert block['nominal'][fig] == pytest.approx(nom[fig], rel=1e-6), fig
        assert block['optimised'][fig] == pytest.approx(opt[fig], rel=1e-6), fig
    expected = 100 * (1 - opt['weighted_rms_m_s2'] / nom['weighted_rms_m_s2'])
    assert result['improvement_percent'] == pytest.approx(expected, abs=1e-4)
    assert result['improvement_percent'] > 0
    assert block['quantity'] == 'seat.acceleration' and block['preset'] == 'plausible'
    assert png.read_bytes()[:8] == PNG_MAGIC


@pytest.mark.parametrize('argv, field', [
    (['invariant-ga', '--cushion-stiffness-bounds-n-per-m', '50000', '40000'],
     'cushion_stiffness_bounds_n_per_m: lower bound 50000 is above upper bound 40000'),
    (['invariant-ga', '--occupant-mass-bounds-kg', '-1', '62'], 'occupant_mass_bounds_kg'),
    (['invariant-ga', '--weights', '0', '0', '0', '0'], 'weights'),
    (['comfort', '--seat-damping-bounds-n-s-per-m', '5000', '50'],
     'seat_damping_bounds_n_s_per_m'),
    (['comfort', '--seat-stiffness-bounds-n-per-m', '0', '1000'],
     'seat_stiffness_bounds_n_per_m'),
    (['invariant-closed-form', '--occupant-mass-kg=-61'], 'occupant_mass_kg'),
    (['invariant-closed-form', '--duration-s=-1'], 'duration_s'),
    (['comfort', '--static-sag-limit-m=-0.01'], 'static_sag_limit_m'),
    (['comfort', '--static-sag-limit-m', '0.075', '--seat-stiffness-bounds-n-per-m',
      '5000', '9000'], 'static_sag_limit_m'),                  # needs Kp >= 9243.6 N/m
])
def test_bad_input_exits_2_naming_the_field(capsys, argv, field):
    assert main(['seat-opt', *argv]) == 2
    err = capsys.readouterr().err
    assert field in err and len(err.strip().splitlines()) == 1, err


@pytest.mark.parametrize('argv, option', [
    (['invariant-ga', '--seat-stiffness-bounds-n-per-m', '72000'],
     '--seat-stiffness-bounds-n-per-m'),                      # one number, two expected
    (['comfort', '--base', 'floor'], '--base'),     # the comfort method has no 2-dof base
    (['invariant-ga', '--algorithm', 'pso'], '--algorithm'),
    (['comfort', '--population', '2.5'], '--population'),
])
def test_malformed_options_are_refused_by_the_parser(capsys, argv, option):
    with pytest.raises(SystemExit) as done:
        main(['seat-opt', *argv])
    assert done.value.code == 2
    assert option in capsys.readouterr().err


def run_quietly(argv):
    """main(argv) with stdout captured (for module-scoped fixtures): (status, stdout)."""
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        status = main(argv)
    return status, buffer.getvalue()


PARETO = ['seat-opt', 'comfort', '--pareto', '--population', '8',
          '--generations', '4', '--seed', '5']


@pytest.fixture(scope='module')
def pareto_runs(tmp_path_factory):
    """The same seeded --pareto run twice: JSON, and text with --png."""
    status, text = run_quietly(PARETO + ['--json'])
    assert status == 0
    png = tmp_path_factory.mktemp('pareto') / 'front.png'
    status, out = run_quietly(PARETO + ['--png', str(png)])
    assert status == 0
    return json.loads(text), out, png


def test_pareto_front_of_comfort_against_seat_travel(pareto_runs):
    """NSGA-II front: mutually non-dominated, a real trade-off, each point re-run by hand."""
    result = pareto_runs[0]
    points = result['pareto']
    assert len(points) >= 2
    f = np.array([[p['weighted_rms_m_s2'], p['travel']] for p in points])
    for i in range(len(f)):
        dominated = np.all(f <= f[i], axis=1) & np.any(f < f[i], axis=1)
        assert not dominated.any(), points[i]
    # sorted by travel: less travel costs comfort
    assert np.all(np.diff(f[:, 1]) >= 0) and np.all(np.diff(f[:, 0]) <= 1e-12)
    for p in (points[0], points[-1]):
        accel, travel = comfort_run_by_hand(p['seat_stiffness'], p['seat_damping'])
        assert np.abs(travel).max() == pytest.approx(p['travel'], rel=1e-6)
        assert figures(accel, 500.0)['weighted_rms_m_s2'] == pytest.approx(
            p['weighted_rms_m_s2'], rel=1e-6)


@pytest.mark.parametrize('limit', [0.1, 0.0])
def test_static_sag_limit_option_reaches_the_optimiser(capsys, limit):
    """--static-sag-limit 0.1: Kp >= (m_occ + m_seat) g / 0.1 = 6932.7 N/m by hand; 0 disables
    the limit and the optimum goes back below it, to the soft end of the default box.
    """
    result = run_json(capsys, 'seat-opt', 'comfort', '--static-sag-limit-m',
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
    assert main(['seat-opt', 'invariant-closed-form', '--base', 'track']) == 0
    out = capsys.readouterr().out
    assert 'preset: not used (track applied directly)' in out and 'preset None' not in out
    assert main(['seat-opt', 'invariant-closed-form', '--base', 'floor']) == 0
    assert 'preset: plausible' in capsys.readouterr().out


def test_comfort_text_output_names_the_seat_suspension_and_its_sag(capsys):
    assert main(['seat-opt', 'comfort', '--population', '4', '--generations', '3',
                 '--seed', '3']) == 0
    out = capsys.readouterr().out
    assert 'Ks = Kp N/m' in out and 'static sag m' in out
    assert 'Kp lower bound in force: static_sag_limit' in out
    # text mode prints no JSON; a feasible result has no warning
    assert not any(line.lstrip().startswith('{') for line in out.splitlines())
    assert 'WARNING' not in out


def test_pareto_front_is_a_text_table_and_a_png_panel(pareto_runs):
    """Text: one row per JSON point (index, Kp, Cp, a_w, travel, within the 0.05 m default
    travel limit), in the JSON order; no JSON in the text. PNG: a real PNG, two panels
    stacked (before/after above, front below: taller than wide, 8 x 8 in at 120 dpi).
    """
    result, out, png = pareto_runs
    lines = [line.split() for line in out.splitlines()]
    start = next(i for i, line in enumerate(out.splitlines())
                 if line.startswith('Pareto front'))
    assert f"{len(result['pareto'])} points" in out.splitlines()[start]
    assert lines[start + 1] == ['#', 'Kp', 'N/m', 'Cp', 'N', 's/m', 'a_w', 'm/s^2', 'travel',
                                'm', 'within', 'travel', 'limit']
    rows = lines[start + 3:start + 3 + len(result['pareto'])]
    for n, (row, p) in enumerate(zip(rows, result['pareto'], strict=True), 1):
        assert row == [str(n), f"{p['seat_stiffness']:.0f}", f"{p['seat_damping']:.0f}",
                       f"{p['weighted_rms_m_s2']:.4f}", f"{p['travel']:.4f}",
                       'yes' if p['travel'] <= 0.05 else 'no'], (n, row)
    assert not any(line.lstrip().startswith(('{', '[')) for line in out.splitlines())
    data = png.read_bytes()
    assert data[:8] == PNG_MAGIC and data[12:16] == b'IHDR'
    width, height = int.from_bytes(data[16:20], 'big'), int.from_bytes(data[20:24], 'big')
    assert (width, height) == (960, 960)
    assert f'plot: {png} (before/after above, Pareto front below)' in out


#: --travel-limit 1 mm: below what any seat in the box reaches on the paper track (the
#: nominal seat travels 6 mm); seeded, small budget.
INFEASIBLE = ['seat-opt', 'comfort', '--travel-limit-m', '0.001', '--population',
              '4', '--generations', '6', '--seed', '3']


@pytest.fixture(scope='module')
def infeasible_runs():
    status, text = run_quietly(INFEASIBLE + ['--json'])
    assert status == 0
    status, out = run_quietly(INFEASIBLE)
    assert status == 0                       # infeasible is a result, not an error
    return json.loads(text), out


def test_comfort_text_warns_when_the_travel_limit_cannot_be_met(infeasible_runs):
    """The optimum re-run by hand breaks the 1 mm limit: the text says so in a WARNING line
    with the travel and the excess (4 significant digits); the JSON keeps feasible false.
    """
    result, out = infeasible_runs
    assert result['feasible'] is False
    _, travel = comfort_run_by_hand(result['Kp'], result['Cp'])
    peak = float(np.abs(travel).max())
    assert peak > 0.001
    _, nominal_travel = comfort_run_by_hand(90000.0, 400.0)
    assert np.abs(nominal_travel).max() > 0.001            # the nominal seat breaks it too
    assert (OCCUPANT + SEAT) * G / result['Kp'] <= 0.075   # the static sag is within its limit
    warnings = [line for line in out.splitlines() if line.startswith('WARNING')]
    assert len(warnings) == 1
    assert warnings[0].startswith('WARNING: no feasible seat within the bounds:')
    found = re.search(r'seat travel ([0-9.e-]+) m > travel limit ([0-9.e-]+) m, by '
                      r'([0-9.e-]+) m \(\+(\d+) %\)', warnings[0])
    assert found, warnings[0]
    assert float(found[1]) == pytest.approx(peak, rel=1e-3)
    assert float(found[2]) == 0.001
    assert float(found[3]) == pytest.approx(peak - 0.001, rel=2e-3)
    assert int(found[4]) == pytest.approx(100 * (peak - 0.001) / 0.001, abs=1)
    assert 'static sag' not in warnings[0] and 'nominal seat is infeasible too' in warnings[0]
    assert 'optimum (INFEASIBLE)' in out
    assert re.search(r'improvement over the nominal seat: [0-9.-]+ % \(INFEASIBLE', out)
    assert not any(line.lstrip().startswith('{') for line in out.splitlines())


def on_bound_by_hand(value, low, high):
    """'lower', 'upper' or None: within 1 % of the box's log10 width of a bound."""
    tol = 0.01 * math.log10(high / low)
    if math.log10(value / low) <= tol:
        return 'lower'
    return 'upper' if math.log10(high / value) <= tol else None


def test_an_optimum_close_to_its_bounds_is_reported_on_them(infeasible_runs):
    """The review's case: an optimum pressed against the box stops short of the bounds
    (here Kp a little under 200000 N/m, Cp a little over 50 N s/m) and was reported as
    'none'. Each variable by hand against the box (Kp from the 0.075 m static sag by hand up
    to 200000, Cp 50..5000): the text names exactly the bounds it is within 1 % of.
    """
    result, out = infeasible_runs
    kp_min = (OCCUPANT + SEAT) * G / 0.075
    boxes = {'Kp': (kp_min, 200000.0, 'N/m'), 'Cp': (50.0, 5000.0, 'N s/m')}
    line = next(line for line in out.splitlines() if line.startswith('optimum on a bound'))
    assert line.startswith('optimum on a bound (within 1 % of the log10 width of the box):')
    near_not_on = 0
    for symbol, (low, high, unit) in boxes.items():
        value = result[symbol]
        side = on_bound_by_hand(value, low, high)
        if side is None:
            assert f'{symbol} =' not in line
            continue
        bound = low if side == 'lower' else high
        near_not_on += abs(value - bound) > 1e-6 * bound
        source = 'static_sag_limit' if (symbol, side) == ('Kp', 'lower') else 'user'
        found = re.search(rf'{symbol} = ([0-9.e+]+) on the {side} bound ([0-9.e+]+) '
                          rf'{unit} \({source}\)', line)
        assert found, line
        assert float(found[1]) == pytest.approx(value, rel=1e-5)
        assert float(found[2]) == pytest.approx(bound, rel=1e-5)
    assert near_not_on >= 1          # the case the old 1e-6 relative tolerance missed
    assert result['active_bounds_tolerance'] == 0.01


def test_an_optimum_forced_onto_bounds_names_them(capsys):
    """Cp capped at 300 N s/m and Kp floored by the 0.075 m static sag: the optimum sits on
    both, and re-run by hand, moving either inwards (stiffer Kp, softer Cp) worsens a_w.
    """
    assert main(['seat-opt', 'comfort', '--seat-damping-bounds-n-s-per-m', '50', '300',
                 '--population', '4', '--generations', '3', '--seed', '3']) == 0
    out = capsys.readouterr().out
    line = next(line for line in out.splitlines() if line.startswith('optimum on a bound'))
    kp_min = (OCCUPANT + SEAT) * G / 0.075
    kp = re.search(r'Kp = ([0-9.e+]+) on the lower bound ([0-9.e+]+) N/m \(static_sag_limit\)',
                   line)
    cp = re.search(r'Cp = ([0-9.e+]+) on the upper bound 300 N s/m \(user\)', line)
    assert kp and cp, line
    assert float(kp[2]) == pytest.approx(kp_min, rel=1e-5)
    kp, cp = float(kp[1]), float(cp[1])
    aw = figures(comfort_run_by_hand(kp, cp)[0], 500.0)['weighted_rms_m_s2']
    assert figures(comfort_run_by_hand(1.05 * kp, cp)[0], 500.0)['weighted_rms_m_s2'] > aw
    assert figures(comfort_run_by_hand(kp, 0.95 * cp)[0], 500.0)['weighted_rms_m_s2'] > aw
    assert 'WARNING' not in out


def test_help_says_what_ks_cs_mean_per_method(capsys):
    with pytest.raises(SystemExit):
        main(['seat-opt', '--help'])
    out = capsys.readouterr().out
    assert 'CUSHION' in out and 'SEAT SUSPENSION' in out
    assert all(method in out for method in ('invariant-closed-form', 'invariant-ga', 'comfort'))
    with pytest.raises(SystemExit):
        main(['seat-opt', 'comfort', '--help'])
    out = ' '.join(capsys.readouterr().out.split())
    assert '--static-sag-limit-m' in out and 'second panel' in out
    assert '(default: 0.075)' in out and '[m]' in out          # from the settings' spec


class Terminal(io.StringIO):
    """A stream that says it is a terminal."""

    def isatty(self):
        return True


@pytest.mark.parametrize('stdout_tty, stderr_tty, json_flag, wanted', [
    (True, True, False, True), (False, True, False, False), (True, False, False, False),
    (True, True, True, False)])
def test_a_progress_bar_only_for_a_terminal(stdout_tty, stderr_tty, json_flag, wanted):
    from afv_ride.cli.seat_opt import progress_bar_wanted
    streams = [Terminal() if tty else io.StringIO() for tty in (stdout_tty, stderr_tty)]
    args = build_parser().parse_args(
        ['seat-opt', 'invariant-closed-form'] + (['--json'] if json_flag else []))
    assert progress_bar_wanted(args, *streams) is wanted


@pytest.mark.parametrize('json_flag', [False, True])
def test_seat_opt_on_a_terminal_draws_its_progress_bar_on_stderr(monkeypatch, json_flag):
    """On a terminal the bar (tqdm) goes to stderr, the result to stdout; with --json, or
    when stdout is not a terminal (every other test here), stderr stays empty.
    """
    out, err = Terminal(), Terminal()
    monkeypatch.setattr(sys, 'stdout', out)
    monkeypatch.setattr(sys, 'stderr', err)
    assert main(['seat-opt', 'invariant-closed-form'] + (['--json'] if json_flag else [])) == 0
    if json_flag:
        assert err.getvalue() == '' and json.loads(out.getvalue())['Ks'] > 0
    else:
        assert 'seat-opt invariant-closed-form: 0 evaluations' in err.getvalue()
        assert 'method 1 (eq 17)' in out.getvalue() and 'evaluations' not in out.getvalue()


def test_seat_opt_not_on_a_terminal_prints_no_bar(capsys):
    assert main(['seat-opt', 'invariant-closed-form']) == 0
    assert capsys.readouterr().err == ''
