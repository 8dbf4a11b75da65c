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

from afv_dynamics.model.params import preset_path
from afv_ride.cli.main import main
from afv_ride.runs import OPTION_NAMES, RunSpec, RunSpecError
from afv_terrain.run import SettingError

AFV_RIDE = Path(sys.executable).parent / 'afv-ride'
DAQ_BAG = Path(__file__).resolve().parents[3] / 'bags' / 'synthetic_paper_track' / 'bag'
SHORT = ['--duration', '0.5']       # on code that does not refuse, the ride is short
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
    ('speed', ['--speed-kmh', '1e6', *SHORT], '--speed-kmh: expected 0 < speed <= 150 km/h, '
     'got 1e+06'),
    ('duration-negative', ['--duration', '-1'], '--duration: expected 0 <= duration <= 86400 s, '
     'got -1'),
    ('duration-nan', ['--duration', 'nan'], '--duration: expected 0 <= duration <= 86400 s, '
     'got nan'),
    ('duration-one-sample', ['--duration', '0.001'], '--duration: expected at least 2 sample '
     'periods (>= 0.002 s at 1000 Hz) or 0 for the whole pass, got 0.001'),
    ('duration-endless', ['--profile', 'sinusoid', '--duration', '0'], '--duration: 0 means the '
     'whole pass of a bounded road, and sinusoid is endless; give a duration > 0 s'),
    ('rate-zero', ['--rate', '0', *SHORT], '--rate: expected 500 <= rate <= 10000 Hz (the ISO '
     '2631-1 Wk weighting of the comfort figures needs >= 500 Hz), got 0'),
    ('rate-below-wk', ['--rate', '100', *SHORT], '--rate: expected 500 <= rate <= 10000 Hz (the '
     'ISO 2631-1 Wk weighting of the comfort figures needs >= 500 Hz), got 100'),
    ('amplitude', ['--amplitude', '-1', *SHORT], '--amplitude: expected 0 <= amplitude <= 2 m, '
     'got -1'),
    ('wavelength', ['--wavelength', '0', *SHORT], '--wavelength: expected 0.01 <= wavelength '
     '<= 1000 m, got 0'),
    ('road-class', ['--profile', 'iso8608', '--road-class', 'Z', *SHORT], '--road-class: '
     "expected an ISO 8608 road class, one of A B C D E F G H, got 'Z'"),
    ('seed-negative', ['--profile', 'iso8608', '--seed', '-1', *SHORT], '--seed: expected 0 <= '
     'seed <= 2147483647, got -1'),
    ('seed-not-iso', ['--seed', '3', *SHORT], '--seed: applies to profile iso8608, not '
     'paper-track'),
    ('road-class-with-csv', ['--profile', 'csv', '--csv', '{good}', '--road-class', 'C', *SHORT],
     '--road-class: applies to profile iso8608, not csv'),
    ('csv-with-paper-track', ['--csv', '{good}', *SHORT], '--csv: applies to profile csv, not '
     'paper-track'),
    ('amplitude-with-iso', ['--profile', 'iso8608', '--amplitude', '0.1', *SHORT], '--amplitude: '
     'applies to profiles paper-track, sinusoid, bump, not iso8608'),
    ('csv-three-columns', ['--profile', 'csv', '--csv', '{three}', *SHORT], '{three}:1: expected '
     "2 columns (distance m, elevation m) separated by commas, got 3: '0,0,1'"),
    ('csv-missing', ['--profile', 'csv', '--csv', '{missing}', *SHORT], '{missing}: cannot read '
     'profile: No such file or directory'),
    ('csv-not-given', ['--profile', 'csv', *SHORT], '--csv: the csv profile needs a profile file '
     '(two columns: distance m, elevation m)'),
    ('seat-x', ['--seat-x', '1000', *SHORT], f'--seat-x: expected a seat position on the hull, '
     f'{HULL}, got 1000'),
    ('seat-stiffness', ['--seat-stiffness', '-5', *SHORT], '--seat-stiffness: expected 0 < Kp '
     '<= 1e+08 N/m, got -5'),
    ('seat-damping', ['--seat-damping', '0', *SHORT], '--seat-damping: expected 0 < Cp <= '
     '1e+07 N s/m, got 0'),
    ('preset-typo', ['--preset', '{vehicle}', *SHORT], "{vehicle}: unknown key "
     "'vehicle.chassis_masss'; did you mean 'vehicle.chassis_mass'?"),
    ('png-folder', ['--png', '{missing}/plot.png', *SHORT], '--png: directory {missing} does '
     'not exist (for {missing}/plot.png)'),
]
RIDE_CASES = CASES + [
    ('highpass', ['--compare-with', str(DAQ_BAG), '--sensor-highpass', '-1', *SHORT],
     '--sensor-highpass: expected 0 < cutoff < 500 Hz (half the --rate), got -1'),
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
    assert main(['simulate', '--duration', '86400', '--rate', '10000']) == 2
    _check_one_line(capsys.readouterr().err, 'simulate',
                    '--duration: 8.64e+08 samples (86400 s at 10000 Hz) are over the 2e+07 a '
                    'batch run holds in memory; shorten the run or lower the rate')


# --- core level ----------------------------------------------------------------------------
@pytest.mark.parametrize('changes, message', [
    ({'speed_kmh': 1e6}, 'speed_kmh: expected 0 < speed <= 150 km/h, got 1e+06'),
    ({'duration_s': -1.0}, 'duration_s: expected 0 <= duration <= 86400 s, got -1'),
    ({'duration_s': math.nan}, 'duration_s: expected 0 <= duration <= 86400 s, got nan'),
    ({'sample_rate_hz': 0.0}, 'sample_rate_hz: expected 500 <= rate <= 10000 Hz (the ISO '
     '2631-1 Wk weighting of the comfort figures needs >= 500 Hz), got 0'),
    ({'profile_options': {'amplitude': -1.0}}, 'amplitude: expected 0 <= amplitude <= 2 m, '
     'got -1'),
    ({'profile_options': {'wavelength': 0.0}}, 'wavelength: expected 0.01 <= wavelength <= '
     '1000 m, got 0'),
    ({'profile': 'iso8608', 'profile_options': {'road_class': 'Z'}}, 'iso_class: expected an '
     "ISO 8608 road class, one of A B C D E F G H, got 'Z'"),
    ({'profile_options': {'road_class': 'C'}}, 'road_class: applies to profile iso8608, not '
     'paper-track'),
    ({'profile_options': {'cycles': 3}}, 'profile_options: unknown option(s) cycles; expected '
     'amplitude, wavelength, road_class, seed, path'),
    ({'profile': 'cobbles'}, 'profile: expected one of paper-track, sinusoid, bump, iso8608, csv, '
     "got 'cobbles'"),
    ({'input_mode': 'printed'}, "input_mode: expected one of full, paper, got 'printed'"),
    ({'seat_x': 1000.0}, f'override: seat_x (Xp, m): expected a seat position on the hull, '
     f'{HULL}, got 1000'),
    ({'seat_stiffness': -5.0}, 'override: seat_stiffness (Kp, N/m): expected 0 < Kp <= 1e+08 '
     'N/m, got -5'),
])
def test_validate_names_the_fields(changes, message):
    with pytest.raises(ValueError) as error:
        RunSpec(**changes).validate()
    assert str(error.value) == message


def test_validate_names_the_options_when_told():
    with pytest.raises(SettingError) as error:
        RunSpec(speed_kmh=1e6).validate(OPTION_NAMES)
    assert str(error.value) == '--speed-kmh: expected 0 < speed <= 150 km/h, got 1e+06'
    with pytest.raises(RunSpecError) as error:
        RunSpec(profile='sinusoid', duration_s=0.0).validate(OPTION_NAMES)
    assert str(error.value).startswith('--duration: 0 means the whole pass')


def test_a_valid_run_gives_the_terrain_plan():
    """The plan is the terrain node's: duration x rate samples (6 s at 1 kHz), the run's
    speed, and the road the batch run samples.
    """
    spec = RunSpec(profile='iso8608', profile_options={'road_class': 'D', 'seed': 4},
                   speed_kmh=30.0, duration_s=2.5, sample_rate_hz=800.0, seat_x=1.0)
    plan = spec.validate(OPTION_NAMES, batch=True)
    assert plan.sample_count == 2000
    assert plan.sampler.speed == pytest.approx(30.0 / 3.6)
    assert plan.profile.road_class.letter == 'D' and plan.profile.seed == 4
    x = [0.0, 3.3, 17.0]
    assert spec.road().elevation(x).tolist() == plan.profile.elevation(x).tolist()
    # a bounded road with duration 0: the whole pass
    assert RunSpec(duration_s=0.0).validate().sample_count > 2
