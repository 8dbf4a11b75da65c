"""afv-ride seat-opt ride-limit: JSON and text contract, PNG, defaults from the settings, and
one-line errors (exit 2).

The before and after speeds are checked against ``afv-ride ride-limit`` (the ride-limit
command's own path from options to case) for the preset's seat and for the chosen one.
"""
import contextlib
import io
import json

import pytest
from afv_mobility.ride_limits.seat_settings import AFV_RIDE_REQUEST_TYPES, RideLimitRequest

from afv_interfaces.specs import field, fields
from afv_ride.cli.main import build_parser, main
from afv_seat_opt.settings import REQUEST_TYPES, ComfortRequest

PNG_MAGIC = b'\x89PNG\r\n\x1a\n'
ROAD = ['--preset', 'plausible', '--road-class', 'E']
SCAN = ['--lowest-kmh', '30', '--highest-kmh', '120', '--step-kmh', '15', '--points', '128']
QUICK = ['seat-opt', 'ride-limit', *ROAD, *SCAN, '--population', '3', '--generations', '3']


def run_quietly(argv):
    """main(argv) with stdout captured (for module-scoped fixtures): (status, stdout)."""
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        status = main(argv)
    return status, buffer.getvalue()


@pytest.fixture(scope='module')
def runs(tmp_path_factory):
    """The same seeded run twice: JSON, and text with --png."""
    status, text = run_quietly(QUICK + ['--json'])
    assert status == 0
    png = tmp_path_factory.mktemp('ride_limit') / 'seat.png'
    status, out = run_quietly(QUICK + ['--png', str(png)])
    assert status == 0
    return json.loads(text), out, png


def ride_limit_speed(*seat):
    status, text = run_quietly(['ride-limit', *ROAD, *SCAN, *seat, '--json'])
    assert status == 0
    return json.loads(text)['ride_limiting_speed_kmh']


def test_json_states_the_seat_the_speeds_before_and_after_and_the_limits(runs):
    result, _, _ = runs
    assert result['method'] == 'ride-limit'
    assert result['Ks'] == result['Kp'] == result['seat_stiffness']
    assert result['Cs'] == result['Cp'] == result['seat_damping']
    assert result['criterion']['name'] == 'absorbed-power' and result['criterion']['limit'] == 6
    assert result['road']['road_class'] == 'E'
    nominal, optimum = result['nominal'], result['optimum']
    assert (nominal['seat_stiffness'], nominal['seat_damping']) == (90000.0, 400.0)
    for seat in (nominal, optimum):
        assert seat['reached'] is True and seat['outcome'] == 'crossed'
        assert seat['absorbed_power_w'] == pytest.approx(6.0, rel=0.01)
    before = ride_limit_speed()
    after = ride_limit_speed('--seat-stiffness-n-per-m', repr(result['Kp']),
                             '--seat-damping-n-s-per-m', repr(result['Cp']))
    assert nominal['ride_limiting_speed_kmh'] == pytest.approx(before, abs=1e-9)
    assert result['ride_limiting_speed_kmh'] == pytest.approx(after, abs=1e-9)
    assert result['improvement_kmh'] == pytest.approx(after - before, abs=1e-9)
    assert result['improvement_kmh'] > 0 and result['reached'] is True
    limits = result['constraints']
    assert limits['travel_limit_m'] == 0.05 and limits['static_sag_limit_m'] == 0.075
    assert limits['travel_m'] <= 0.05 * (1 + 1e-9) and limits['static_sag_m'] <= 0.075
    assert limits['travel_within_limit'] and limits['static_sag_within_limit']
    assert result['feasible'] is True
    assert limits['travel_speed_kmh'] == result['ride_limiting_speed_kmh']
    assert set(result['active_bounds']) == {'seat_stiffness', 'seat_damping'}


def test_text_is_a_table_of_both_seats_and_the_png_is_written(runs):
    result, out, png = runs
    assert 'seat suspension' in out and 'ride-limiting speed km/h' in out
    rows = {cells[0]: cells for cells in map(str.split, out.splitlines())
            if cells and cells[0] in ('nominal', 'optimum') and cells[1].isdigit()}
    assert rows['nominal'][1:3] == ['90000', '400']
    assert rows['optimum'][1:3] == [f"{result['Kp']:.0f}", f"{result['Cp']:.0f}"]
    assert rows['optimum'][3] == f"{result['ride_limiting_speed_kmh']:.1f}"
    assert (f"{result['nominal']['ride_limiting_speed_kmh']:.1f} -> "
            f"{result['ride_limiting_speed_kmh']:.1f} km/h "
            f"({result['improvement_kmh']:+.1f} km/h") in out
    assert 'WARNING' not in out
    assert f'plot: {png}' in out and png.read_bytes()[:8] == PNG_MAGIC


def test_no_feasible_seat_is_a_warning_and_marked_in_the_table():
    status, out = run_quietly(QUICK + ['--travel-limit-m', '0.001'])
    assert status == 0
    assert 'WARNING: no feasible seat within the bounds' in out and '--travel-limit-m' in out
    assert 'optimum (INFEASIBLE)' in out


def test_cli_defaults_are_the_settings_objects_and_share_the_comfort_limits():
    from afv_ride.cli.seat_opt import ride_limit_request
    request = ride_limit_request(build_parser().parse_args(['seat-opt', 'ride-limit']))
    for f in fields(RideLimitRequest):
        assert getattr(request, f.name) is f.default, f.name
    for name in ('travel_limit_m', 'static_sag_limit_m', 'seat_stiffness_bounds_n_per_m',
                 'seat_damping_bounds_n_s_per_m'):
        assert field(RideLimitRequest, name).default is field(ComfortRequest, name).default
        assert field(RideLimitRequest, name).spec is field(ComfortRequest, name).spec
    # the scan's defaults are the ride-limit core's own objects
    from afv_mobility.ride_limits.scan import SpeedScan
    for name in ('lowest_kmh', 'step_kmh', 'tolerance_kmh'):
        assert field(RideLimitRequest, name).default is getattr(SpeedScan(), name), name
    # afv-ride runs it; the seat_optimiser node (afv_seat_opt) cannot, and does not offer it
    assert 'ride-limit' in AFV_RIDE_REQUEST_TYPES and 'ride-limit' not in REQUEST_TYPES


@pytest.mark.parametrize('argv, named', [
    (['--criterion', 'peak-g'], 'criterion'),
    (['--criterion', 'absorbed-power:x'], '--criterion'),
    (['--highest-kmh', '200'], '--highest-kmh'),
    (['--lowest-kmh', '50', '--highest-kmh', '40'], '--highest-kmh'),
    (['--rms-elevation-m', '2'], 'rms_elevation_m'),
    (['--seat-damping-bounds-n-s-per-m', '5000', '50'], 'seat_damping_bounds_n_s_per_m'),
    (['--static-sag-limit-m', '0.075', '--seat-stiffness-bounds-n-per-m', '5000', '9000'],
     'static_sag_limit_m'),                                  # needs Kp >= 9243.6 N/m
    (['--preset', 'nosuch'], "'nosuch'"),
    (['--png', '/nonexistent-folder/seat.png'], '--png'),
])
def test_bad_input_exits_2_in_one_line(capsys, argv, named):
    assert main(['seat-opt', 'ride-limit', *argv]) == 2
    captured = capsys.readouterr()
    err = captured.err
    assert named in err and len(err.strip().splitlines()) == 1, err
    assert err.startswith('afv-ride seat-opt: error: ') and captured.out == ''


@pytest.mark.parametrize('argv, named', [
    # 'C' is the default (the very object, once interned): still a conflict
    (['--road-class', 'C', '--rms-elevation-m', '0.01'], 'not allowed with'),
    (['--rms-elevation-m', '0.01', '--road-class', 'D'], 'not allowed with'),
    (['--road-class', 'Z'], '--road-class'),
    (['--population', '2.5'], '--population'),
])
def test_malformed_options_are_refused_by_the_parser(capsys, argv, named):
    with pytest.raises(SystemExit) as done:
        main(['seat-opt', 'ride-limit', *argv])
    assert done.value.code == 2
    assert named in capsys.readouterr().err
