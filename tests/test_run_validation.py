"""A run is validated whole before any node, bag or batch exists (RunSpec.validate).

Through the real CLI (``afv-ride ride`` in a subprocess, ``afv-ride simulate`` in process):
exit 2, one line on stderr naming the option and what was expected, printed once, no
traceback, and nothing at the bag path (not even its parent directory). At the core level:
the same errors from :meth:`RunSpec.validate`, naming the fields or the options.
"""
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from afv_dynamics.model.params import load_preset, preset_path
from afv_ride.cli.main import main
from afv_ride.cli.run_options import OPTION_NAMES
from afv_ride.run.spec import RunSpec, RunSpecError
from afv_terrain.run import SettingError

AFV_RIDE = Path(sys.executable).parent / 'afv-ride'
DAQ_BAG = Path(__file__).resolve().parents[3] / 'bags' / 'synthetic_paper_track' / 'bag'
SHORT = ['--duration-s', '0.5']       # on code that does not refuse, the ride is short
HULL = "-2.7 <= Xp <= 2.5 m (between the rear and front road wheels of 'plausible')"


def _files(tmp_path: Path) -> dict[str, str]:
    """Input files of the cases, written into ``tmp_path``."""
    three = tmp_path / 'three_columns.csv'
    three.write_text('0,0,1\n1,0.1,1\n2,0,1\n', encoding='utf-8')
    good = tmp_path / 'good.csv'
    good.write_text('0 0\n1 0.1\n2 0\n', encoding='utf-8')
    typo = yaml.safe_load(preset_path('plausible').read_text())
    typo['vehicle']['chassis_masss'] = 3
    vehicle = tmp_path / 'vehicle.yaml'
    vehicle.write_text(yaml.safe_dump(typo), encoding='utf-8')
    return {'three': str(three), 'good': str(good), 'vehicle': str(vehicle),
            'missing': str(tmp_path / 'absent.csv')}


# (id, arguments, the error after 'error: '); {three} etc. are the files of _files().
CASES = [
    ('speed', ['--speed-kmh', '1e6', *SHORT], '--speed-kmh: expected a number > 0 and <= 150 '
     '(km/h), got 1000000.0'),
    ('duration-negative', ['--duration-s', '-1'], '--duration-s: expected a number >= 0 and '
     '<= 86400 (s), got -1.0'),
    ('duration-nan', ['--duration-s', 'nan'], '--duration-s: expected a number >= 0 and <= '
     '86400 (s), got nan'),
    ('duration-one-sample', ['--duration-s', '0.001'], '--duration-s: expected at least 2 '
     'sample periods (>= 0.002 s at 1000 Hz) or 0 for the whole pass, got 0.001'),
    ('duration-endless', ['--profile', 'sinusoid', '--duration-s', '0'], '--duration-s: 0 means '
     'the whole pass of a bounded road, and sinusoid is endless; give a duration > 0 s'),
    ('rate-zero', ['--sample-rate-hz', '0', *SHORT], '--sample-rate-hz: expected a number >= 1 '
     'and <= 10000 (Hz), got 0.0'),
    ('rate-below-wk', ['--sample-rate-hz', '100', *SHORT], '--sample-rate-hz: expected 500 <= '
     'sample rate <= 10000 Hz (the ISO 2631-1 Wk weighting of the comfort figures needs >= '
     '500 Hz), got 100'),
    ('amplitude', ['--amplitude-m', '-1', *SHORT], '--amplitude-m: expected a number >= 0 and '
     '<= 2 (m), got -1.0'),
    ('wavelength', ['--wavelength-m', '0', *SHORT], '--wavelength-m: expected a number >= 0.01 '
     'and <= 1000 (m), got 0.0'),
    ('seed-negative', ['--profile', 'iso8608', '--road-seed', '-1', *SHORT], '--road-seed: '
     'expected an integer >= 0 and <= 2.14748e+09, got -1'),
    ('seed-not-iso', ['--road-seed', '3', *SHORT], '--road-seed: applies to profile iso8608, '
     'not paper-track'),
    ('road-class-with-csv', ['--profile', 'csv', '--csv-path', '{good}', '--road-class', 'C',
                             *SHORT], '--road-class: applies to profile iso8608, not csv'),
    ('csv-with-paper-track', ['--csv-path', '{good}', *SHORT], '--csv-path: applies to profile '
     'csv, not paper-track'),
    ('amplitude-with-iso', ['--profile', 'iso8608', '--amplitude-m', '0.1', *SHORT],
     '--amplitude-m: applies to profiles paper-track, sinusoid, bump, not iso8608'),
    ('default-value-given', ['--profile', 'iso8608', '--wavelength-m', '4', *SHORT],
     '--wavelength-m: applies to profiles paper-track, sinusoid, bump, not iso8608'),
    ('csv-three-columns', ['--profile', 'csv', '--csv-path', '{three}', *SHORT], '{three}:1: '
     "expected 2 columns (distance m, elevation m) separated by commas, got 3: '0,0,1'"),
    ('csv-missing', ['--profile', 'csv', '--csv-path', '{missing}', *SHORT], '{missing}: cannot '
     'read profile: No such file or directory'),
    ('csv-not-given', ['--profile', 'csv', *SHORT], '--csv-path: the csv profile needs a '
     'profile file (two columns: distance m, elevation m)'),
    ('seat-x', ['--seat-x-m', '1000', *SHORT], f'--seat-x-m: expected a seat position on the '
     f'hull, {HULL}, got 1000'),
    ('seat-stiffness', ['--seat-stiffness-n-per-m', '-5', *SHORT], '--seat-stiffness-n-per-m: '
     'expected a number > 0 and <= 1e+08 (N/m), or none, got -5.0'),
    ('seat-damping', ['--seat-damping-n-s-per-m', '0', *SHORT], '--seat-damping-n-s-per-m: '
     'expected a number > 0 and <= 1e+07 (N s/m), or none, got 0.0'),
    ('preset-typo', ['--preset', '{vehicle}', *SHORT], "{vehicle}: unknown key "
     "'vehicle.chassis_masss'; did you mean 'vehicle.chassis_mass'?"),
    ('png-folder', ['--png', '{missing}/plot.png', *SHORT], '--png: directory {missing} does '
     'not exist (for {missing}/plot.png)'),
]
RIDE_CASES = CASES + [
    ('highpass', ['--compare-with', str(DAQ_BAG), '--sensor-highpass-hz', '-1', *SHORT],
     '--sensor-highpass-hz: expected 0 < cutoff < 500 Hz (half the --sample-rate-hz), got -1'),
    ('no-record', ['--no-record', *SHORT], '--record and --no-record: give one of them'),
]


def _filled(args, message, files):
    return [a.format(**files) for a in args], message.format(**files)


def _check_one_line(stderr: str, command: str, message: str) -> None:
    lines = stderr.splitlines()
    assert lines == [f'afv-ride {command}: error: {message}'], stderr
    assert 'Traceback' not in stderr


@pytest.mark.parametrize('args, message', [case[1:] for case in RIDE_CASES],
                         ids=[case[0] for case in RIDE_CASES])
def test_ride_refuses_before_anything_exists(tmp_path, args, message):
    files = _files(tmp_path)
    args, message = _filled(args, message, files)
    bag = tmp_path / 'runs' / 'bag'
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    done = subprocess.run([str(AFV_RIDE), 'ride', *args, '--record', str(bag)],
                          capture_output=True, text=True, timeout=300, env=env)
    assert done.returncode == 2, done.stderr
    _check_one_line(done.stderr, 'ride', message)
    assert done.stdout == ''
    assert not bag.parent.exists()                # no bag, no empty bag, no directory


def test_ride_refuses_an_existing_bag_and_leaves_it_alone(tmp_path):
    bag = tmp_path / 'bag'
    bag.mkdir()
    (bag / 'keep.txt').write_text('mine')
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    done = subprocess.run([str(AFV_RIDE), 'ride', *SHORT, '--record', str(bag)],
                          capture_output=True, text=True, timeout=300, env=env)
    assert done.returncode == 2, done.stderr
    _check_one_line(done.stderr, 'ride', f'--record: {bag} exists already; give a new bag '
                                         'directory (a bag is never overwritten)')
    assert sorted(p.name for p in bag.iterdir()) == ['keep.txt']


@pytest.mark.parametrize('args, message', [case[1:] for case in CASES],
                         ids=[case[0] for case in CASES])
def test_simulate_refuses_the_same_runs(tmp_path, capsys, args, message):
    args, message = _filled(args, message, _files(tmp_path))
    assert main(['simulate', *args]) == 2
    captured = capsys.readouterr()
    _check_one_line(captured.err, 'simulate', message)
    assert captured.out == ''


def test_simulate_refuses_a_batch_over_its_memory_limit(capsys):
    assert main(['simulate', '--duration-s', '86400', '--sample-rate-hz', '10000']) == 2
    _check_one_line(capsys.readouterr().err, 'simulate',
                    '--duration-s: 8.64e+08 samples (86400 s at 10000 Hz) are over the 2e+07 a '
                    'batch run holds in memory; shorten the run or lower the rate')


# --- core level ----------------------------------------------------------------------------
@pytest.mark.parametrize('changes, message', [
    ({'speed_kmh': 1e6}, 'speed_kmh: expected a number > 0 and <= 150 (km/h), got 1000000.0'),
    ({'duration_s': -1.0}, 'duration_s: expected a number >= 0 and <= 86400 (s), got -1.0'),
    ({'duration_s': math.nan}, 'duration_s: expected a number >= 0 and <= 86400 (s), got nan'),
    ({'sample_rate_hz': 100.0}, 'sample_rate_hz: expected 500 <= sample rate <= 10000 Hz (the '
     'ISO 2631-1 Wk weighting of the comfort figures needs >= 500 Hz), got 100'),
    ({'amplitude_m': -1.0}, 'amplitude_m: expected a number >= 0 and <= 2 (m), got -1.0'),
    ({'profile': 'iso8608', 'road_class': 'Z'}, "road_class: expected one of A, B, C, D, E, F, "
     "G, H, got 'Z'"),
    ({'road_class': 'C'}, 'road_class: applies to profile iso8608, not paper-track'),
    ({'cycles': 3}, 'unknown run setting(s) cycles; expected '),
    ({'profile': 'cobbles'}, "profile: expected one of paper-track, sinusoid, bump, iso8608, "
     "csv, got 'cobbles'"),
    ({'input_mode': 'printed'}, "input_mode: expected one of full, paper, got 'printed'"),
    ({'seat_x_m': 1000.0}, f'seat_x_m: expected a seat position on the hull, {HULL}, got 1000'),
    ({'seat_stiffness_n_per_m': -5.0}, 'seat_stiffness_n_per_m: expected a number > 0 and <= '
     '1e+08 (N/m), or none, got -5.0'),
])
def test_validate_names_the_fields(changes, message):
    with pytest.raises(ValueError) as error:
        RunSpec.of(**changes).validate()
    assert str(error.value).startswith(message)


def test_validate_names_the_options_when_told():
    with pytest.raises(SettingError) as error:
        RunSpec.of(sample_rate_hz=100.0).validate(OPTION_NAMES)
    assert str(error.value).startswith('--sample-rate-hz: expected 500 <= sample rate')
    with pytest.raises(RunSpecError) as error:
        RunSpec.of(profile='sinusoid', duration_s=0.0).validate(OPTION_NAMES)
    assert str(error.value).startswith('--duration-s: 0 means the whole pass')


def test_a_valid_run_gives_the_terrain_plan():
    """The plan is the terrain node's: duration x rate samples (6 s at 1 kHz), the run's
    speed, the preset's wheels and the road the batch run samples.
    """
    spec = RunSpec.of(profile='iso8608', road_class='D', road_seed=4, speed_kmh=30.0,
                      duration_s=2.5, sample_rate_hz=800.0, seat_x_m=1.0, preset='paper')
    plan = spec.validate(OPTION_NAMES, batch=True)
    assert plan.sample_count == 2000
    assert plan.sampler.speed == pytest.approx(30.0 / 3.6)
    assert plan.profile.road_class.letter == 'D' and plan.profile.seed == 4
    positions = load_preset('paper').vehicle.wheel_positions
    assert list(spec.terrain_settings().wheel_positions_m) == list(positions)
    x = [0.0, 3.3, 17.0]
    assert spec.road().elevation(x).tolist() == plan.profile.elevation(x).tolist()
    # a bounded road with duration 0: the whole pass
    assert RunSpec.of(duration_s=0.0).validate().sample_count > 2
