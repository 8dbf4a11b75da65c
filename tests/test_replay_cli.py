"""`afv-ride daq replay` end to end: in-process through the entry point and as a subprocess."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from afv_data.bags import BagWriter, read_messages
from afv_data.bags.messages import imu_bytes
from rclpy.node import Node
from sensor_msgs.msg import Imu

from afv_interfaces import names
from afv_interfaces.names import absolute
from afv_interfaces.qos import SIMULATION_CHAIN
from afv_interfaces.testing import LoggedProcess, executor_with, ros_context
from afv_ride.cli.main import main

T0 = 1_700_000_000_000_000_000
N = 40


@pytest.fixture
def bag(tmp_path):
    path = tmp_path / 'daq'
    with BagWriter(path) as writer:
        writer.add_topic(absolute(names.DAQ_IMU), 'sensor_msgs/msg/Imu')
        for i in range(N):
            stamp = T0 + i * 1_000_000                          # 1 kHz
            writer.write(absolute(names.DAQ_IMU), stamp, imu_bytes(stamp, 0.1 * i, 'crew_seat'))
    return path


def test_replay_fast_json_forces_localhost(bag, guarded_init, capsys):
    code = main(['daq', 'replay', str(bag), '--fast', '--json'])
    out = capsys.readouterr().out
    assert guarded_init == [True]
    assert code == 0
    result = json.loads(out)
    assert result == {'bag': str(bag), 'published': N, 'messages_in_bag': N,
                      'topics': [absolute(names.DAQ_IMU)], 'loops': 0, 'done': True, 'error': None,
                      'skipped_topics': {}}


def _one_error_line(err: str) -> str:
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1, err
    assert lines[0].startswith('afv-ride daq: error: '), err
    return lines[0]


def test_replay_text_output_and_errors(tmp_path, bag, guarded_init, capsys):
    assert main(['daq', 'replay', str(bag), '--fast']) == 0
    assert capsys.readouterr().out.strip() == f'{bag}: {N} messages replayed'
    missing = tmp_path / 'no_such_bag'
    assert main(['daq', 'replay', str(missing), '--fast']) == 2    # refused before ROS
    captured = capsys.readouterr()
    line = _one_error_line(captured.err)
    assert str(missing) in line and 'does not exist' in line and captured.out == ''
    not_a_bag = tmp_path / 'not_a_bag'
    not_a_bag.mkdir()
    assert main(['daq', 'replay', str(not_a_bag), '--fast', '--json']) == 2
    captured = capsys.readouterr()
    assert str(not_a_bag) in _one_error_line(captured.err) and captured.out == ''
    assert main(['daq', 'replay', str(bag), '--playback-rate', '0']) == 2      # refused before ROS
    assert '--playback-rate' in capsys.readouterr().err
    assert guarded_init == [True]                   # only the first call started ROS


def test_replay_start_offset_beyond_the_bag_is_refused(bag, guarded_init, capsys):
    # N messages 1 ms apart: the bag spans (N - 1) ms from its first to its last message
    span_s = (N - 1) * 1e-3
    assert main(['daq', 'replay', str(bag), '--fast', '--start-offset-s', '100']) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert '--start-offset-s 100 s' in line and str(bag) in line and f'{span_s:g} s long' in line
    assert guarded_init == []                       # refused before ROS started
    # at the span exactly, the last message (and only it) is played
    assert main(['daq', 'replay', str(bag), '--fast', '--start-offset-s', f'{span_s:g}',
                 '--json']) == 0
    assert json.loads(capsys.readouterr().out)['published'] == 1


def test_replay_node_start_offset_beyond_the_bag_exits_2(bag):
    """The node executable refuses the offset in one line naming it and the bag's duration,
    exit status 2 (it used to play nothing and exit 0).
    """
    node = Path(sys.executable).with_name('daq_replay_node')
    argv = ([str(node)] if node.exists()
            else [sys.executable, '-m', 'afv_ride.nodes.daq_replay_node'])
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    with LoggedProcess(argv + ['--ros-args', '-p', f'bag_path:={bag}', '-p',
                               'start_offset_s:=100.0'], env=env) as proc:
        status = proc.wait(timeout=120)
        err = proc.stderr
    lines = [line for line in err.splitlines() if line.strip()]
    assert status == 2, err
    assert len(lines) == 1 and 'Traceback' not in err, err
    assert 'start_offset_s 100 s' in lines[0] and str(bag) in lines[0]
    assert f'{(N - 1) * 1e-3:g} s long' in lines[0]


def test_replay_signal_never_lands_between_a_publish_and_its_count(bag, guarded_init,
                                                                   monkeypatch, capsys):
    """SIGTERM right after a message went out, before the node counted it: the summary still
    counts it (the flake of test_replay_cli_sigterm_is_a_clean_stop under load, made
    deterministic: the signal is sent from inside the publish).
    """
    from rclpy.publisher import Publisher
    real_publish = Publisher.publish
    published_here = []

    def publish_then_signal(self, msg):
        real_publish(self, msg)
        if self.topic_name == absolute(names.DAQ_IMU):
            published_here.append(msg)
            if len(published_here) == 1:
                os.kill(os.getpid(), signal.SIGTERM)
    monkeypatch.setattr(Publisher, 'publish', publish_then_signal)
    assert main(['daq', 'replay', str(bag), '--fast', '--loop']) == 0
    out = capsys.readouterr().out.strip()
    assert published_here
    assert out == f'{bag}: {len(published_here)} messages replayed'


def test_replay_signal_while_the_bag_is_checked_is_status_130(bag, guarded_init, monkeypatch,
                                                              capsys):
    """A signal before ROS starts ends the command as Ctrl-C anywhere in afv-ride: 130, no
    traceback, ROS never started.
    """
    import afv_data.bags
    real_bag_info = afv_data.bags.bag_info

    def bag_info_then_signal(path):
        os.kill(os.getpid(), signal.SIGINT)
        return real_bag_info(path)
    monkeypatch.setattr(afv_data.bags, 'bag_info', bag_info_then_signal)
    assert main(['daq', 'replay', str(bag), '--fast']) == 130
    captured = capsys.readouterr()
    assert guarded_init == [] and captured.out == '' and 'Traceback' not in captured.err


def test_replay_signal_while_the_node_starts_is_a_clean_stop(bag, guarded_init, monkeypatch,
                                                            capsys):
    """SIGTERM once ROS is up, before the node plays: status 0, the summary (nothing played)."""
    from afv_ride.nodes import daq_replay_node
    real_init = daq_replay_node.DaqReplayNode.__init__

    def signal_then_init(self, *args, **kwargs):
        os.kill(os.getpid(), signal.SIGTERM)
        real_init(self, *args, **kwargs)
    monkeypatch.setattr(daq_replay_node.DaqReplayNode, '__init__', signal_then_init)
    assert main(['daq', 'replay', str(bag), '--fast', '--json']) == 0
    result = json.loads(capsys.readouterr().out)
    assert guarded_init == [True]
    assert result['published'] == 0 and not result['done'] and result['error'] is None


class Listener(Node):
    def __init__(self, **kwargs):
        super().__init__('cli_listener', **kwargs)
        self.raw = []
        self.create_subscription(Imu, absolute(names.DAQ_IMU), self.raw.append, SIMULATION_CHAIN,
                                 raw=True)


def _afv_ride() -> list[str]:
    script = Path(sys.executable).with_name('afv-ride')
    return [str(script)] if script.exists() else [sys.executable, '-m', 'afv_ride.cli.main']


def test_replay_cli_subprocess_delivers_the_bag(bag):
    """The installed command plays the bag to a subscriber in another process."""
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    expected = [raw for *_, raw in read_messages(bag)]
    with ros_context() as ctx:
        listener = Listener(context=ctx)
        with executor_with(ctx, listener) as ex:
            proc = subprocess.Popen(
                _afv_ride() + ['daq', 'replay', str(bag), '--fast', '--wait-for-subscribers',
                               '1', '--json'],
                env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            try:
                end = time.monotonic() + 120.0
                while proc.poll() is None and time.monotonic() < end:
                    ex.spin_once(timeout_sec=0.02)
                end = time.monotonic() + 60.0       # the rest of the evidence, if late
                while len(listener.raw) < N and time.monotonic() < end:
                    ex.spin_once(timeout_sec=0.02)
            finally:
                if proc.poll() is None:
                    proc.kill()
                out, err = proc.communicate(timeout=30)
    assert proc.returncode == 0, err
    result = json.loads(out)
    assert result['published'] == N and result['done'] is True and result['error'] is None
    assert listener.raw == expected                      # the bag's bytes, in order


def test_replay_cli_sigterm_is_a_clean_stop(bag):
    """SIGTERM stops a looping replay like Ctrl-C: no traceback, the summary, status 0.

    (Status 0 is the documented result of a stop by signal once the command runs; a
    SIGTERM that arrives while Python is still importing, before the handler exists,
    ends the process the default way.)
    """
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    with ros_context() as ctx:
        listener = Listener(context=ctx)
        with executor_with(ctx, listener) as ex:
            proc = subprocess.Popen(_afv_ride() + ['daq', 'replay', str(bag), '--fast', '--loop'],
                                    env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                    text=True)
            try:
                end = time.monotonic() + 120.0          # running: its messages arrive here
                while not listener.raw and proc.poll() is None and time.monotonic() < end:
                    ex.spin_once(timeout_sec=0.02)
                assert listener.raw and proc.poll() is None, 'the replay did not start'
                proc.send_signal(signal.SIGTERM)
                out, err = proc.communicate(timeout=60)
            finally:
                if proc.poll() is None:
                    proc.kill()
                    proc.communicate(timeout=30)
    assert 'Traceback' not in err and 'error' not in err.lower(), err
    assert proc.returncode == 0, err
    published = int(out.strip().removeprefix(f'{bag}: ').removesuffix(' messages replayed'))
    # the summary counts every message that went out: at least those that arrived here
    # (a signal no longer lands between a publish and its count)
    assert published >= len(listener.raw) >= 1
