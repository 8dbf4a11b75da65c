"""afv-ride subcommands: JSON contracts, physical oracles, and clear errors on bad input."""
import json

import numpy as np
import pytest

from afv_ride.cli.main import main


def run_json(capsys, *argv):
    assert main(list(argv) + ['--json']) == 0
    return json.loads(capsys.readouterr().out)


def test_help_lists_every_subcommand(capsys):
    with pytest.raises(SystemExit) as done:
        main(['--help'])
    assert done.value.code == 0
    out = capsys.readouterr().out
    for command in ('modes', 'freqresp', 'simulate', 'ride', 'daq', 'compare', 'seat-opt'):
        assert command in out


def test_modes_json_shows_the_errata_chassis_modes(capsys):
    modes = run_json(capsys, 'modes', '--preset', 'plausible')
    assert all({'frequency_hz', 'damping_ratio', 'dominant_dof'} <= set(m) for m in modes)
    by_dof = {}
    for m in modes:
        by_dof.setdefault(m['dominant_dof'], []).append(m)
    # ERRATA 8: with the swapped values, lightly damped modes near 0.86 Hz and 2.2 Hz.
    assert by_dof['chassis_pitch'][0]['frequency_hz'] == pytest.approx(0.86, abs=0.02)
    assert by_dof['chassis_bounce'][0]['frequency_hz'] == pytest.approx(2.2, abs=0.06)
    assert by_dof['chassis_pitch'][0]['damping_ratio'] < 0.3
    paper = run_json(capsys, 'modes', '--preset', 'paper')
    chassis = [m for m in paper if m['dominant_dof'] in ('chassis_bounce', 'chassis_pitch')]
    assert chassis[0]['kind'] == 'real'       # ERRATA 8: grossly overdamped as printed


def test_freqresp_low_frequency_limit_follows_the_ground(capsys):
    """All seven wheels in phase at f -> 0: every vertical dof moves with the road."""
    args = ['freqresp', '--fmin-hz', '0.001', '--fmax-hz', '0.002', '--points', '2']
    for i in range(1, 8):
        args += ['--input', f'wheel_{i}']
    for output in ('head', 'seat', 'chassis_bounce', 'chassis_pitch'):
        args += ['--output', output]
    result = run_json(capsys, *args)
    total = {}
    for pair in result['pairs']:
        mag = 10 ** (pair['magnitude_db'][0] / 20)
        phase = np.radians(pair['phase_deg'][0])
        total[pair['output']] = total.get(pair['output'], 0) + mag * np.exp(1j * phase)
    for out in ('head.displacement', 'seat.displacement', 'chassis_bounce.displacement'):
        assert abs(total[out]) == pytest.approx(1.0, abs=1e-4)
    assert abs(total['chassis_pitch.displacement']) < 1e-4


def test_simulate_json_and_input_modes(capsys):
    full = run_json(capsys, 'simulate', '--duration-s', '3')
    assert set(full) >= {'seat', 'head', 'run'}
    for where in ('seat', 'head'):
        assert set(full[where]) >= {'peak_m_s2', 'rms_m_s2'}
        assert 0 < full[where]['rms_m_s2'] < full[where]['peak_m_s2']
    paper_b = run_json(capsys, 'simulate', '--duration-s', '3', '--input-mode', 'paper')
    assert paper_b['run']['input_mode'] == 'paper'
    assert paper_b['seat']['peak_m_s2'] != full['seat']['peak_m_s2']   # ERRATA 2 term dropped
    assert full['run']['wheel_lags_s'][1] == pytest.approx(0.072, abs=5e-4)
    assert full['run']['wheel_lags_s'][4] == pytest.approx(0.297, abs=5e-4)


@pytest.mark.ros
def test_ride_json_equals_offline_simulation(capsys, tmp_path):
    bag = tmp_path / 'ride_bag'
    live = run_json(capsys, 'ride', '--duration-s', '1.5', '--record', str(bag))
    offline = run_json(capsys, 'simulate', '--duration-s', '1.5')
    for where in ('seat', 'head'):
        assert set(live[where]) == set(offline[where]) >= {'weighted_rms_m_s2',
                                                          'absorbed_power_w'}
        for key, value in offline[where].items():
            assert live[where][key] == (value if key == 'weighting'
                                        else pytest.approx(value, rel=1e-9)), key
    assert live['bag'] == str(bag) and (bag / 'metadata.yaml').is_file()
    assert (bag / 'ride.png').is_file()


def test_seat_opt_method1_reproduces_the_paper(capsys):
    result = run_json(capsys, 'seat-opt', 'invariant-closed-form')
    assert result['Ks'] == pytest.approx(10891.0, abs=0.5)     # section 4.4.1
    assert result['Cs'] == pytest.approx(806.94, abs=0.01)


def test_seat_opt_method2_beats_the_papers_point(capsys):
    result = run_json(capsys, 'seat-opt', 'invariant-ga', '--seed', '2')
    assert {'ms', 'mt', 'Cs', 'Ks', 'Kt', 'objective'} <= set(result)
    assert result['objective'] < 2.85e39 / 1e10                  # ERRATA 10
    assert 60 <= result['ms'] <= 62 and 72000 <= result['Kt'] <= 108000


@pytest.mark.parametrize('argv, expected', [
    (['modes', '--preset', 'nope.yaml'], 'nope.yaml'),
    (['simulate', '--preset', 'papr'], "unknown preset 'papr'"),
    (['simulate', '--speed-kmh', '-5'], 'speed'),
    (['freqresp', '--input', 'wheel_9'], 'wheel_9'),
    (['simulate', '--profile', 'csv'], '--csv-path'),
    (['simulate', '--duration-s', '1e9'], 'duration'),
    (['simulate', '--seat-stiffness-n-per-m', '-5'], '--seat-stiffness-n-per-m'),
    (['seat-opt', 'invariant-ga', '--cushion-stiffness-bounds-n-per-m', '50000', '40000'],
     'cushion_stiffness_bounds'),
])
def test_bad_input_is_a_clear_error(capsys, argv, expected):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert expected.lower() in err.lower(), err


@pytest.mark.ros
@pytest.mark.parametrize('argv, expected', [
    (['dynamics_node', '--ros-args', '-p', 'preset:=bogus'], "unknown preset 'bogus'"),
    (['dynamics_node', '--ros-args', '-p', 'seat_stiffness_n_per_m:=-5.0'],
     'seat_stiffness_n_per_m'),
    (['terrain_node', '--ros-args', '-p', 'speed_kmh:=40'], 'DOUBLE'),
    (['seat_optimiser_node', '--ros-args', '-p', 'method:=bogus'], 'method'),
    (['daq_replay_node'], 'bag_path'),
])
def test_nodes_refuse_bad_start_parameters_with_one_line(argv, expected):
    import os
    import subprocess
    import sys
    from pathlib import Path
    exe = Path(sys.executable).parent / argv[0]
    done = subprocess.run([str(exe), *argv[1:]], capture_output=True, text=True, timeout=60,
                          env=dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST'))
    assert done.returncode == 2, done.stderr
    assert expected in done.stderr and 'Traceback' not in done.stderr


@pytest.mark.ros
def test_ride_refuses_a_bag_that_is_not_a_daq_recording(capsys, tmp_path):
    model_bag = tmp_path / 'model_run'
    assert main(['ride', '--duration-s', '0.3', '--record', str(model_bag), '--json']) == 0
    capsys.readouterr()
    out = tmp_path / 'second'
    assert main(['ride', '--duration-s', '0.3', '--record', str(out),
                 '--compare-with', str(model_bag)]) == 2
    assert '/daq/seat/imu' in capsys.readouterr().err
    assert not out.exists()                       # nothing recorded for a refused run
    assert main(['ride', '--duration-s', '0.3', '--sensor-highpass-hz', '0.5']) == 2
    assert '--compare-with' in capsys.readouterr().err


def test_ride_stopped_by_ctrl_c_leaves_a_readable_bag(tmp_path):
    """SIGINT once seat accelerations are flowing (seen by a subscriber of our own): exit 130,
    no traceback, and a closed bag whose counts a second reader (mcap) confirms.
    """
    import os
    import signal
    import subprocess
    import sys
    from pathlib import Path

    import rclpy
    from afv_data.bags import bag_info
    from mcap.reader import make_reader
    from sensor_msgs.msg import Imu

    from afv_interfaces import names
    from afv_interfaces.qos import SIMULATION_CHAIN
    from afv_interfaces.testing import executor_with, ros_context, spin_until
    bag = tmp_path / 'stopped'
    proc = subprocess.Popen([str(Path(sys.executable).parent / 'afv-ride'), 'ride', '--realtime',
                             '--duration-s', '30', '--record', str(bag)],
                            env=dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST'),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        with ros_context() as ctx:
            seen = []
            probe = rclpy.create_node('ctrl_c_probe', context=ctx)
            probe.create_subscription(Imu, names.SEAT_IMU, seen.append,
                                      SIMULATION_CHAIN)
            with executor_with(ctx, probe) as ex:
                assert spin_until(ex, lambda: len(seen) >= 200 or proc.poll() is not None,
                                  120.0), 'no seat acceleration within 120 s'
        assert proc.poll() is None, proc.communicate()
    finally:
        proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert 'Traceback' not in err and 'closed and readable' in err
    info = bag_info(bag)
    recorded = info.topics['/dynamics/seat/imu'].message_count
    assert recorded >= 1
    [mcap_file] = bag.glob('*.mcap')
    with open(mcap_file, 'rb') as stream:
        channels = {c.id: c.topic for c in make_reader(stream).get_summary().channels.values()}
        stream.seek(0)
        counted = sum(1 for _, channel, _ in make_reader(stream).iter_messages()
                      if channel.topic == '/dynamics/seat/imu')
    assert '/dynamics/seat/imu' in channels.values()
    assert counted == recorded
