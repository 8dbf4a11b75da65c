"""Two namespaced graphs as separate processes at once: each recorder keeps to its own.

/vehicle_1 runs in fast mode (its terrain publishes the global /clock; dynamics and
recorder on sim time), /vehicle_2 in real time (no clock of its own), both at the same
time in one ROS domain, every node started as ``ros2 run`` starts it (the console script,
``--ros-args -r __ns:=/vehicle_N``, ``--params-file``), the recorders with their default
``topics``. Each bag holds its own graph's topics, /clock only in /vehicle_1's (its own
terrain's, within its run's simulation time), and on /diagnostics the
statuses of its own nodes only. Evidence, not waits: the recorders' subscriptions (their
log lines), the terrains' exit at the end of their runs, and the recorders' own counts on
/diagnostics before they are stopped.
"""
from __future__ import annotations

import contextlib
import os
import signal
import sys
from pathlib import Path

import rclpy
import yaml
from afv_data.bags.testing import decoded_messages
from diagnostic_msgs.msg import DiagnosticArray

from afv_interfaces import names
from afv_interfaces.messages import diagnostic_values
from afv_interfaces.qos import STATUS
from afv_interfaces.testing import LoggedProcess, executor_with, ros_context, spin_until

VENV_BIN = Path(sys.executable).parent
SRC = Path(__file__).resolve().parents[1] / 'src'
# A fast-mode terrain advertises /clock from its start, so the recorder finds it in the same
# discovery as the wheel inputs, before the run streams.
RUNS = {'/vehicle_1': {'mode': 'fast', 'duration_s': 3.0, 'speed_kmh': 30.0,
                       'sample_rate_hz': 1000.0},
        '/vehicle_2': {'mode': 'realtime', 'duration_s': 1.5, 'speed_kmh': 50.0,
                       'sample_rate_hz': 200.0}}


def _samples(ns: str) -> int:
    return round(RUNS[ns]['duration_s'] * RUNS[ns]['sample_rate_hz'])



def _terrain_file(tmp_path: Path, ns: str) -> Path:
    path = tmp_path / f'terrain_{ns.strip("/")}.yaml'
    path.write_text(yaml.safe_dump({'/**': {'ros__parameters': {
        **RUNS[ns], 'min_subscribers': 2, 'start_delay_s': 0.2,
        'exit_when_done': True}}}))
    return path


def test_two_namespaced_graphs_of_processes_each_record_only_their_own(tmp_path):
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    bags = {ns: tmp_path / ns.strip('/') for ns in RUNS}
    counts: dict[str, dict[str, int]] = {ns: {} for ns in RUNS}   # each recorder's own

    def on_diagnostics(array):
        for s in array.status:
            for ns in RUNS:
                if s.hardware_id == f'{ns}/{names.NODE_RECORDER}':
                    counts[ns] = {k: int(v) for k, v in diagnostic_values(s).items()
                                  if k.startswith('/')}

    with contextlib.ExitStack() as stack, ros_context() as ctx:
        probe = rclpy.create_node('isolation_probe', context=ctx)
        probe.create_subscription(DiagnosticArray, names.DIAGNOSTICS, on_diagnostics, STATUS)
        ex = stack.enter_context(executor_with(ctx, probe))
        recorders, terrains = {}, {}
        for ns, run in RUNS.items():
            ros_args = ['--ros-args', '-r', f'__ns:={ns}']
            sim_time = ['-p', 'use_sim_time:=true'] if run['mode'] == 'fast' else []
            recorders[ns] = stack.enter_context(LoggedProcess(
                [VENV_BIN / 'recorder_node', *ros_args, '--params-file',
                 SRC / 'afv_ride' / 'config' / 'recorder.yaml', '-p', f'bag_path:={bags[ns]}',
                 *sim_time], env=env))
            stack.enter_context(LoggedProcess(
                [VENV_BIN / 'dynamics_node', *ros_args, '--params-file',
                 SRC / 'afv_dynamics' / 'config' / 'dynamics.yaml', *sim_time], env=env))
        for ns, recorder in recorders.items():
            # the recorder has discovered its dynamics node: the graph is connected
            seat = names.absolute(names.SEAT_IMU, ns)
            assert recorder.wait_for_line(f'recording {seat} ', timeout=120), recorder.text
        for ns in RUNS:
            terrains[ns] = stack.enter_context(LoggedProcess(
                [VENV_BIN / 'terrain_node', '--ros-args', '-r', f'__ns:={ns}',
                 '--params-file', _terrain_file(tmp_path, ns)], env=env))
        for terrain in terrains.values():
            assert terrain.wait(timeout=300) == 0, terrain.text      # its run is over
        # each recorder says (on /diagnostics) it has written its whole run's wheel inputs
        wheels = {ns: names.absolute(names.WHEEL_INPUTS, ns) for ns in RUNS}
        assert spin_until(ex, lambda: all(counts[ns].get(wheels[ns]) == _samples(ns)
                                          for ns in RUNS), 120.0), counts
        for recorder in recorders.values():
            recorder.signal(signal.SIGINT)
        for recorder in recorders.values():
            assert recorder.wait(timeout=60) == 0, recorder.text
    for ns in RUNS:
        _check_own_bag(ns, decoded_messages(bags[ns]))


def _check_own_bag(ns: str, recorded: dict[str, list]) -> None:
    other, = set(RUNS) - {ns}
    topics = set(recorded)
    assert names.absolute(names.SEAT_IMU, ns) in topics, topics
    assert len(recorded[names.absolute(names.WHEEL_INPUTS, ns)]) == _samples(ns)
    assert not any(t.startswith(other + '/') for t in topics), (ns, sorted(topics))
    assert topics - {names.CLOCK, names.DIAGNOSTICS} == {t for t in topics
                                                         if t.startswith(ns + '/')}
    # /clock: only the fast-mode graph's own terrain publishes one
    if RUNS[ns]['mode'] == 'fast':
        ticks = [m.clock.sec * 10**9 + m.clock.nanosec for m in recorded[names.CLOCK]]
        assert ticks and max(ticks) <= RUNS[ns]['duration_s'] * 1e9, ticks[-5:]
    else:
        assert names.CLOCK not in topics, sorted(topics)
    # /diagnostics: the statuses of its own nodes only, and those of both its publishers
    ids = {s.hardware_id for a in recorded[names.DIAGNOSTICS] for s in a.status}
    assert ids and all(i.startswith(ns + '/') for i in ids), (ns, ids)
    assert {f'{ns}/{names.NODE_DYNAMICS}', f'{ns}/{names.NODE_RECORDER}'} <= ids, ids
