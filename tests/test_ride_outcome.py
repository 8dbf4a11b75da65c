"""afv-ride ride says whether its run is complete and how far it fell behind real time.

A run that loses samples on the way (the dynamics node here drops a few of its inputs,
as a reliable queue that overflows would) ends as incomplete: exit status 1, a line that
says what is missing, ``complete: false`` in the JSON, and comfort figures marked
incomplete in the bag. Counts are compared with the test's own (the samples it dropped).
"""
import json

import pytest
from afv_data.bags import read_messages
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.serialization import deserialize_message

from afv_dynamics.nodes import dynamics_node
from afv_interfaces import names
from afv_interfaces.messages import diagnostic_values, stamp_to_ns
from afv_interfaces.names import absolute
from afv_ride.cli.main import main
from afv_ride.cli.ride import EXIT_INCOMPLETE

DROPPED = (100, 400, 401, 750)      # sample indices the dynamics node never gets


@pytest.fixture
def lossy_dynamics(monkeypatch):
    """The dynamics node loses the samples at DROPPED (index from the first stamp seen)."""
    original = dynamics_node.DynamicsNode._on_wheel_inputs
    first = {}

    def on_wheel_inputs(self, msg):
        stamp_ns = stamp_to_ns(msg.header.stamp)
        first.setdefault(id(self), stamp_ns)
        if round((stamp_ns - first[id(self)]) / 1e6) in DROPPED:     # 1 kHz
            return
        original(self, msg)
    monkeypatch.setattr(dynamics_node.DynamicsNode, '_on_wheel_inputs', on_wheel_inputs)


def test_a_run_that_loses_samples_exits_1_and_says_what_is_missing(lossy_dynamics, tmp_path,
                                                                    capsys):
    bag = tmp_path / 'lossy'
    status = main(['ride', '--duration-s', '1', '--record', str(bag), '--json'])
    captured = capsys.readouterr()
    assert status == EXIT_INCOMPLETE == 1
    result = json.loads(captured.out)
    stepped = 1000 - len(DROPPED)
    assert result['complete'] is False
    assert result['completeness'] == {'complete': False, 'samples_seen': stepped,
                                      'samples_announced': 1000, 'terrain_done': True}
    assert f'stepped {stepped} of 1000 samples' in result['incomplete_reason']
    assert f'{absolute(names.SEAT_IMU)}: {stepped} of 1000' in result['incomplete_reason']
    assert result['samples'] == stepped                  # the figures are of what arrived
    assert 'run incomplete' in captured.err and f'{stepped} of 1000' in captured.err
    # The dynamics node's last comfort figures in the bag are marked as partial.
    last = [deserialize_message(raw, DiagnosticArray)
            for _, _, _, raw in read_messages(bag, [absolute(names.COMFORT)])][-1]
    seat, = [s for s in last.status if s.name.endswith('seat')]
    values = diagnostic_values(seat)
    assert seat.message == 'incomplete' and seat.level == DiagnosticStatus.WARN
    assert values['complete'] == 'false' and values['samples_seen'] == str(stepped)


def test_a_whole_run_is_complete_and_fast_mode_has_no_lag(capsys):
    assert main(['ride', '--duration-s', '0.5', '--no-record', '--json']) == 0
    result = json.loads(capsys.readouterr().out)
    assert result['complete'] is True and result['incomplete_reason'] is None
    assert result['completeness']['samples_seen'] == 500 == result['samples']
    lag = result['real_time_lag']
    assert lag['applicable'] is False and 'simulation time' in lag['reason']


def test_realtime_ride_reports_its_lag_in_json_and_text(capsys):
    assert main(['ride', '--realtime', '--duration-s', '0.5', '--no-record', '--json']) == 0
    lag = json.loads(capsys.readouterr().out)['real_time_lag']
    assert lag['applicable'] is True and lag['samples'] == 500 and lag['limit_s'] == 0.05
    # The terrain publishes sample k once it is due, so no output precedes its stamp.
    assert lag['max_s'] >= lag['p95_s'] and lag['max_s'] >= lag['current_s'] > -1e-3
    assert 0 <= lag['over_limit'] <= 500 and isinstance(lag['behind'], bool)
    assert isinstance(lag['fell_behind'], bool) and lag['window_samples'] == 500
    assert main(['ride', '--realtime', '--duration-s', '0.5', '--no-record']) == 0
    out = capsys.readouterr().out
    assert 'real-time lag (output vs wall clock)' in out and 'of 500 samples over 50 ms' in out
    assert main(['ride', '--duration-s', '0.5', '--no-record']) == 0
    assert 'real-time lag' not in capsys.readouterr().out     # fast mode: not applicable
