"""SIGINT and SIGTERM end every executable cleanly, at any moment, however many arrive.

Each executable runs as its own process (``.venv/bin/<exe>``, as a user or ``ros2 run``
starts it) and gets its stop signal at a moment shown by evidence, never after a fixed
sleep: during its imports (a heavy extension module mapped into the process), once it is
up (its node seen in the ROS graph, or its log line), and while data flows through
terrain -> dynamics -> recorder (seat accelerations received here). After the first
signal the same signal is sent again every 20 ms until the process ends: the second
Ctrl-C that ``ros2 launch`` forwards, and more. A clean end is status 0 (130 for the
``afv-ride`` tool) and nothing alarming on stderr. A malformed ROS argument is one line
naming it, status 2.
"""
from __future__ import annotations

import os
import re
import signal
import sys
import time
from pathlib import Path

import pytest

from afv_interfaces import names
from afv_interfaces.testing import (
    LoggedProcess,
    executor_with,
    mapped_files,
    ros_context,
    spin_until,
)

pytestmark = pytest.mark.ros

VENV_BIN = Path(sys.executable).parent
ROOT = Path(__file__).resolve().parents[1]
DAQ_BAG = ROOT / 'bags' / 'synthetic_paper_track' / 'bag'
#: What a clean end must not print.
ALARMS = re.compile(r'Traceback|Error|Exception|KeyboardInterrupt|Failed to|Segmentation'
                    r'|Aborted')
#: Extension modules loaded by the heavy imports of every executable (numpy, rclpy).
HEAVY = ('_multiarray_umath', 'librcl.so', '_rclpy_pybind11')
NODE_NAMES = {'terrain_node': 'terrain', 'dynamics_node': 'dynamics',
              'recorder_node': 'recorder', 'daq_replay_node': 'daq_replay',
              'seat_optimiser_node': 'seat_optimiser'}


def _env() -> dict[str, str]:
    # The caller's LOCALHOST, as the README says; the executables put their loopback
    # profile over it themselves.
    return dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', PYTHONUNBUFFERED='1')


def _argv(exe: str, tmp_path: Path) -> list[str]:
    """A command line that keeps ``exe`` running until it is stopped."""
    ros = {
        'terrain_node': ['-p', 'mode:=realtime', '-p', 'min_subscribers:=1'],
        'dynamics_node': [],
        'recorder_node': ['-p', f'bag_path:={tmp_path / "bag"}'],
        'daq_replay_node': ['-p', f'bag_path:={DAQ_BAG}', '-p', 'wait_for_subscribers:=1'],
        'seat_optimiser_node': [],
    }
    if exe == 'afv-ride':
        return [str(VENV_BIN / exe), 'ride', '--realtime', '--duration-s', '30', '--verbose',
                '--record', str(tmp_path / 'ride')]
    return [str(VENV_BIN / exe), '--ros-args', *ros[exe]]


def _clean_status(exe: str) -> int:
    return 130 if exe == 'afv-ride' else 0


def _assert_clean_end(proc: LoggedProcess, exe: str, status: int, moment: str) -> None:
    assert status == _clean_status(exe), (
        f'{exe} stopped {moment}: exit status {status}\n{proc.text}')
    alarm = ALARMS.search(proc.text)
    assert alarm is None, f'{exe} stopped {moment} printed {alarm.group()!r}:\n{proc.text}'


def _wait_until(cond, timeout: float, every_s: float = 0.002) -> bool:
    end = time.monotonic() + timeout
    while not cond():
        if time.monotonic() > end:
            return False
        time.sleep(every_s)            # polling the evidence, not waiting for it to happen
    return True


@pytest.mark.parametrize('exe, sig', [
    ('terrain_node', signal.SIGINT), ('dynamics_node', signal.SIGTERM),
    ('recorder_node', signal.SIGINT), ('daq_replay_node', signal.SIGTERM),
    ('seat_optimiser_node', signal.SIGINT), ('afv-ride', signal.SIGINT),
    ('afv-ride', signal.SIGTERM)])
def test_stop_during_imports(tmp_path, exe, sig):
    with LoggedProcess(_argv(exe, tmp_path), env=_env()) as proc:
        importing = _wait_until(lambda: any(h in m for m in mapped_files(proc.pid)
                                            for h in HEAVY), timeout=60.0)
        assert importing, f'{exe}: no heavy import seen\n{proc.text}'
        proc.signal(sig)
        status = proc.wait(timeout=60.0, repeat=sig)
        _assert_clean_end(proc, exe, status, 'during its imports')


def _graph_names(node) -> set[str]:
    return {name for name, _ in node.get_node_names_and_namespaces()}


@pytest.mark.parametrize('exe, sig', [
    ('recorder_node', signal.SIGINT), ('daq_replay_node', signal.SIGINT),
    ('seat_optimiser_node', signal.SIGTERM), ('dynamics_node', signal.SIGINT)])
def test_stop_once_running_then_again_during_shutdown(tmp_path, exe, sig):
    with ros_context() as ctx, LoggedProcess(_argv(exe, tmp_path), env=_env()) as proc:
        import rclpy
        probe = rclpy.create_node('signal_probe', context=ctx)
        with executor_with(ctx, probe) as ex:
            up = spin_until(ex, lambda: NODE_NAMES[exe] in _graph_names(probe)
                            or proc.proc.poll() is not None, timeout=60.0)
            assert up and proc.proc.poll() is None, f'{exe} never came up\n{proc.text}'
            proc.signal(sig)
            status = proc.wait(timeout=60.0, repeat=sig)
    _assert_clean_end(proc, exe, status, 'once running, and again while shutting down')


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM])
def test_stop_while_data_flows(tmp_path, sig):
    """Terrain -> dynamics -> recorder streaming in real time, all stopped at once."""
    from sensor_msgs.msg import Imu
    exes = ('recorder_node', 'dynamics_node', 'terrain_node')
    argv = {exe: _argv(exe, tmp_path) for exe in exes}
    argv['terrain_node'][-1] = 'min_subscribers:=2'      # dynamics and recorder
    with ros_context() as ctx:
        import rclpy
        probe = rclpy.create_node('signal_probe', context=ctx)
        received = []
        probe.create_subscription(Imu, names.SEAT_IMU, received.append, 1000)
        procs = {}
        try:
            for exe in exes:
                procs[exe] = LoggedProcess(argv[exe], env=_env())
            with executor_with(ctx, probe) as ex:
                flowing = spin_until(ex, lambda: len(received) >= 200 or any(
                    p.proc.poll() is not None for p in procs.values()), timeout=90.0)
                assert flowing and len(received) >= 200, '\n'.join(
                    f'--- {exe}\n{p.text}' for exe, p in procs.items())
            for proc in procs.values():
                proc.signal(sig)
            statuses = {exe: proc.wait(timeout=60.0, repeat=sig) for exe, proc in procs.items()}
        finally:
            for proc in procs.values():
                proc.__exit__(None, None, None)
    for exe, proc in procs.items():
        _assert_clean_end(proc, exe, statuses[exe], 'while data flows')


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM])
def test_ride_stopped_while_streaming(tmp_path, sig):
    exe = 'afv-ride'
    with LoggedProcess(_argv(exe, tmp_path), env=dict(_env(), MPLBACKEND='Agg')) as proc:
        assert proc.wait_for_line(r'\[terrain\]: streaming', timeout=90.0), proc.text
        proc.signal(sig)
        status = proc.wait(timeout=60.0, repeat=sig)
    _assert_clean_end(proc, exe, status, 'while streaming')
    assert 'interrupted after' in proc.stderr, proc.text
    # the ride's bag says so, as an interrupted import's does (compare refuses it)
    from afv_data.bags.completeness import bag_completeness
    mark = bag_completeness(tmp_path / 'ride')
    assert (mark.state, mark.interrupted_by) == ('interrupted', sig.name), proc.text


#: (executable, malformed ROS argument, text the one line must quote)
MALFORMED = [
    ('terrain_node', ['-p', 'mode:='], '-p mode:='),
    ('dynamics_node', ['-p', '{bad'], '-p {bad'),
    ('recorder_node', ['-p', 'topics:=[1,a'], '-p topics:=[1,a'),
    ('daq_replay_node', ['-p', 'playback_rate:='], '-p playback_rate:='),
    ('seat_optimiser_node', ['-p', '{bad'], '-p {bad'),
    ('dynamics_node', ['--params-file', '/nonexistent/afv.yaml'], '/nonexistent/afv.yaml'),
    ('terrain_node', ['--bogus-flag'], '--bogus-flag'),
]


def test_malformed_ros_arguments_are_one_line_and_status_2():
    """All at once (each start is an rclpy import): every one must refuse in one line."""
    procs = [(exe, quoted, LoggedProcess([VENV_BIN / exe, '--ros-args', *args], env=_env()))
             for exe, args, quoted in MALFORMED]
    failures = []
    for exe, quoted, proc in procs:
        with proc:
            status = proc.wait(timeout=90.0)
        lines = [line for line in proc.text.splitlines() if line.strip()]
        if status != 2 or len(lines) != 1 or quoted not in lines[0] or exe not in lines[0] \
                or 'Traceback' in proc.text:
            failures.append(f'{exe} {quoted}: status {status}\n{proc.text}')
    assert not failures, '\n\n'.join(failures)


def test_context_shut_down_under_a_publishing_timer_is_a_normal_end():
    """The context shut down from outside the spin loop (rclpy's own handler in another
    program, an embedding application) while a timer publishes: the publish's RCLError
    is part of the end, status 0, no exception out of ``run_node``.
    """
    import rclpy
    from rclpy.node import Node
    from std_msgs.msg import String

    from afv_interfaces.runner import run_node

    class PublishingNode(Node):
        executable = 'publishing_node'

        def __init__(self) -> None:
            super().__init__('publishing_node')
            self.publisher = self.create_publisher(String, '/signals_test/chatter', 10)
            self.ticks = 0
            self.create_timer(0.001, self.tick)

        def tick(self) -> None:
            self.ticks += 1
            if self.ticks == 3:
                rclpy.shutdown()            # the context goes under this callback
            self.publisher.publish(String(data=str(self.ticks)))

    assert run_node(PublishingNode, ['publishing_node']) == 0
