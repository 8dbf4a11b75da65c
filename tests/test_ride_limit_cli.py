"""afv-ride ride-limit: JSON contract, text, PNG, and one-line errors."""
import json

import pytest

from afv_ride.cli.main import main


def run_json(capsys, *argv):
    assert main(['ride-limit', *argv, '--json']) == 0
    return json.loads(capsys.readouterr().out)


def test_random_terrain_json(capsys):
    result = run_json(capsys, '--preset', 'paper', '--road-class', 'D')
    assert {'ride_limiting_speed_kmh', 'criterion', 'value_at_limit', 'reached',
            'scan'} <= set(result)
    assert result['reached'] is True and result['reason'] is None
    assert result['criterion']['name'] == 'absorbed-power'
    assert result['criterion']['limit'] == 6.0 and result['criterion']['unit'] == 'W'
    speed = result['ride_limiting_speed_kmh']
    assert result['value_at_limit'] == pytest.approx(6.0, rel=0.01)
    scan = result['scan']
    assert len(scan['speed_kmh']) == len(scan['value']) == 16      # 5..80 km/h by 5
    assert scan['value'] == scan['absorbed_power_w']
    # The first crossing: every grid speed below it is under the limit, the next above.
    below = [v for s, v in zip(scan['speed_kmh'], scan['value'], strict=True) if s < speed]
    assert below and max(below) < 6.0
    low, high = result['bracket_kmh']
    assert high - low <= 0.1 and low <= speed <= high
    case = result['case']
    assert case['road_class'] == 'D' and case['rms_elevation_in'] == pytest.approx(1.20,
                                                                                   abs=0.005)
    # The same road given by its r.m.s. elevation has the same limit.
    same = run_json(capsys, '--preset', 'paper', '--rms-elevation-m',
                    repr(case['rms_elevation_m']))
    assert same['ride_limiting_speed_kmh'] == pytest.approx(speed, abs=1e-6)
    assert same['case']['road_class'] is None


def test_not_reached_says_why(capsys):
    result = run_json(capsys, '--preset', 'paper', '--road-class', 'D', '--criterion',
                      'aw:50', '--highest-kmh', '20')
    assert result['reached'] is False and result['ride_limiting_speed_kmh'] is None
    assert result['outcome'] == 'not_reached' and '20 km/h' in result['reason']
    lowest = run_json(capsys, '--preset', 'paper', '--road-class', 'H', '--lowest-kmh', '10',
                      '--highest-kmh', '20')
    assert lowest['reached'] is False and lowest['outcome'] == 'exceeded_at_lowest'


def test_obstacle_json_text_and_png(capsys, tmp_path):
    png = tmp_path / 'limit.png'
    args = ['--obstacle-height-m', '0.3', '--lowest-kmh', '30', '--highest-kmh', '40']
    result = run_json(capsys, *args, '--png', str(png))
    assert result['criterion']['name'] == 'peak-g' and result['criterion']['limit'] == 2.5
    assert result['reached'] and 30 < result['ride_limiting_speed_kmh'] < 40
    assert result['case']['filter']['cutoff_hz'] == 30.0
    assert len(result['scan']['peak_m_s2']) == len(result['scan']['speed_kmh']) == 3
    # the criterion's peak is the low-passed one; peak_m_s2 is unfiltered, as in the figures
    assert result['scan']['value'] == pytest.approx(
        [peak / 9.80665 for peak in result['scan']['lowpass_peak_m_s2']], rel=1e-12)
    assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    assert main(['ride-limit', *args]) == 0
    text = capsys.readouterr().out
    assert 'half-round obstacle 0.3 m (11.8 in)' in text
    assert 'ride-limiting speed:' in text and 'peak g' in text


@pytest.mark.parametrize('argv, expected', [
    (['--road-class', 'Z'], "--road-class: expected an ISO 8608 class"),
    (['--criterion', 'speed:3'], '--criterion: expected NAME[:LIMIT]'),
    (['--obstacle-height-m', '0.2', '--criterion', 'absorbed-power'],
     '--criterion: absorbed-power applies to random terrain'),
    (['--criterion', 'peak-g'], '--criterion: peak-g applies to a discrete obstacle'),
    (['--lowpass-hz', '20'], '--lowpass-hz: applies to --obstacle-height-m'),
    (['--obstacle-height-m', '0.2', '--points', '100'], '--points: applies to random terrain'),
    (['--obstacle-height-m', '-1'], '--obstacle-height-m: expected 0 < height <= 2 m'),
    (['--rms-elevation-m', '0'], '--rms-elevation-m: expected 0 < r.m.s. elevation'),
    (['--lowest-kmh', '50', '--highest-kmh', '40'], '--highest-kmh: expected a highest speed'),
    (['--step-kmh', '-5'], '--step-kmh: expected a number > 0'),
    (['--seat-damping-n-s-per-m', '0'], '--seat-damping-n-s-per-m'),
    (['--png', '/nonexistent-dir/x.png'], '--png: directory /nonexistent-dir does not exist'),
])
def test_bad_options_are_one_line_errors(capsys, argv, expected):
    assert main(['ride-limit', *argv]) == 2
    captured = capsys.readouterr()
    assert captured.out == ''
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('afv-ride ride-limit: error: ')
    assert expected in lines[0]
