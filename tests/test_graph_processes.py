"""The ride graph as separate processes, started as ``ros2 run`` would (issue 15).

terrain_node, dynamics_node and recorder_node are the console scripts, each with
``--ros-args``, a ``--params-file`` and ``-p`` overrides (``use_sim_time`` on the dynamics
node and the recorder in fast mode). The evidence is what each process leaves: its exit
status (every node ends with the run, ``exit_when_done``), and the bag: every wheel input,
seat and head acceleration (the independent oracle is the run's own definition, duration x
rate = 6000 samples with stamps k ms), the dynamics node's final comfort status (complete,
6000 samples seen) and the bag's completeness mark. Nothing here waits on time, only on
processes ending (with deadlines), so it holds on a loaded machine
(scripts/stress-test.sh).

A recorder stopped by SIGINT mid-run leaves a bag marked ``interrupted``; ``afv-ride
compare`` refuses it unless ``--accept-partial``.
"""
import os
import signal
import sys
from pathlib import Path

import rclpy
import yaml
from afv_data.bags import bag_info, read_messages
from afv_data.bags.completeness import bag_completeness
from diagnostic_msgs.msg import DiagnosticArray

from afv_interfaces import names
from afv_interfaces.messages import diagnostic_values
from afv_interfaces.qos import STATUS
from afv_interfaces.testing import LoggedProcess, executor_with, ros_context, spin_until
from afv_ride.nodes.run_tally import header_stamp_ns

VENV_BIN = Path(sys.executable).parent
SRC = Path(__file__).resolve().parents[1] / 'src'
RATE_HZ, DURATION_S = 1000.0, 6.0
N = int(RATE_HZ * DURATION_S)
END_TIMEOUT_S = 600.0
#: What the launch file records: the graph's topics (relative: in the recorder's namespace).
TOPICS = ('[terrain/wheel_inputs, terrain/status, dynamics/seat/imu, dynamics/head/imu, '
          'dynamics/comfort, /clock]')       # a deadline for a loaded machine, not a measure


def _env():
    return dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')


def _terrain_file(tmp_path, **values):
    path = tmp_path / 'terrain.yaml'
    path.write_text(yaml.safe_dump({'/**': {'ros__parameters': {
        'sample_rate_hz': RATE_HZ, 'duration_s': DURATION_S, 'min_subscribers': 2,
        'start_delay_s': 0.2, 'exit_when_done': True, **values}}}))
    return path


def _argv(executable, params_file, *overrides):
    argv = [VENV_BIN / executable, '--ros-args', '--params-file', params_file]
    for override in overrides:
        argv += ['-p', override]
    return argv


def _graph(tmp_path, bag, mode, **terrain):
    """The three command lines; ``terrain``: more values of the terrain's parameter file."""
    sim_time = 'true' if mode == 'fast' else 'false'
    return (
        _argv('recorder_node', SRC / 'afv_ride' / 'config' / 'recorder.yaml',
              f'bag_path:={bag}', f'use_sim_time:={sim_time}', 'exit_when_done:=true',
              f'topics:={TOPICS}'),
        _argv('dynamics_node', SRC / 'afv_dynamics' / 'config' / 'dynamics.yaml',
              f'use_sim_time:={sim_time}', 'exit_when_done:=true'),
        _argv('terrain_node', _terrain_file(tmp_path, mode=mode, **terrain)),
    )


def _stamps(bag, topic):
    return [header_stamp_ns(raw) for _, _, _, raw in read_messages(bag, [topic])]


def _wait_recorded(topic, count, *processes):
    """Until the recorder's own count of ``topic`` written, on /diagnostics (it reports every
    discovery period), reaches ``count`` (a deadline for a loaded machine).
    """
    topic = names.absolute(topic)
    with ros_context() as ctx:
        probe = rclpy.create_node('graph_processes_probe', context=ctx)
        written = [0]

        def on_diagnostics(array):
            written.extend(int(diagnostic_values(s).get(topic, 0)) for s in array.status
                           if s.hardware_id == names.absolute(names.NODE_RECORDER))
        probe.create_subscription(DiagnosticArray, names.DIAGNOSTICS, on_diagnostics, STATUS)
        with executor_with(ctx, probe) as ex:
            assert spin_until(ex, lambda: max(written) >= count, 120.0), [
                p.text for p in processes]


def test_fast_mode_across_processes_loses_nothing_and_every_node_ends(tmp_path):
    bag = tmp_path / 'bag'
    # As fast as the terrain can: only the consumers' acknowledgements hold it back (without
    # them the consumers' KEEP_LAST 5000 queues overflow)
    recorder_argv, dynamics_argv, terrain_argv = _graph(tmp_path, bag, 'fast',
                                                        fast_period_s=0.0, fast_batch=1000)
    env = _env()
    with LoggedProcess(recorder_argv, env=env) as recorder, \
            LoggedProcess(dynamics_argv, env=env) as dynamics, \
            LoggedProcess(terrain_argv, env=env) as terrain:
        processes = {'terrain': terrain, 'dynamics': dynamics, 'recorder': recorder}
        statuses = {name: p.wait(END_TIMEOUT_S) for name, p in processes.items()}
        logs = {name: p.text[-3000:] for name, p in processes.items()}
    assert statuses == {'terrain': 0, 'dynamics': 0, 'recorder': 0}, logs
    expected = [round(k * 1e9 / RATE_HZ) for k in range(N)]     # the run's own stamps
    for topic in (names.WHEEL_INPUTS, names.SEAT_IMU, names.HEAD_IMU):
        assert _stamps(bag, names.absolute(topic)) == expected, (topic, logs)
    finals = []
    from rclpy.serialization import deserialize_message
    for _, _, _, raw in read_messages(bag, [names.absolute(names.COMFORT)]):
        array = deserialize_message(raw, DiagnosticArray)
        finals += [diagnostic_values(s) for s in array.status if s.message == 'final']
    assert finals, logs          # seat and head figures of the ended run
    assert all((v['complete'], v['samples_seen']) == ('true', str(N)) for v in finals), [
        (v['complete'], v['samples_seen']) for v in finals]
    mark = bag_completeness(bag)
    assert (mark.state, mark.samples_written, mark.samples_expected) == ('complete', N, N)
    assert 'paced by the acknowledgements of /dynamics, /recorder' in logs['terrain'] or \
        'paced by the acknowledgements of /recorder, /dynamics' in logs['terrain'], logs


def test_a_recorder_stopped_mid_run_leaves_an_interrupted_bag_compare_refuses(tmp_path,
                                                                               capsys):
    from afv_ride.cli.main import main
    bag = tmp_path / 'bag'
    recorder_argv, dynamics_argv, terrain_argv = _graph(tmp_path, bag, 'realtime',
                                                        duration_s=600.0)
    env = _env()
    with LoggedProcess(recorder_argv, env=env) as recorder, \
            LoggedProcess(dynamics_argv, env=env) as dynamics, \
            LoggedProcess(terrain_argv, env=env) as terrain:
        # evidence of a run under way: the recorder has written wheel inputs
        _wait_recorded(names.WHEEL_INPUTS, 100, terrain, recorder)
        recorder.signal(signal.SIGINT)
        assert recorder.wait(60.0) == 0, recorder.text
        logs = recorder.text + dynamics.text
    mark = bag_completeness(bag)
    assert mark.state == 'interrupted' and mark.interrupted_by == 'SIGINT', logs
    assert mark.samples_expected == 600 * int(RATE_HZ) and mark.samples_written >= 100
    assert mark.samples_written == bag_info(bag).topics[
        names.absolute(names.WHEEL_INPUTS)].message_count
    capsys.readouterr()
    topic = names.absolute(names.SEAT_IMU)
    argv = ['compare', str(bag), str(bag), '--topic-a', topic, '--topic-b', topic]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert 'interrupted recording' in err and 'SIGINT' in err and '--accept-partial' in err, err


def test_a_consumer_that_dies_mid_run_does_not_hold_the_run(tmp_path):
    """SIGKILL on the dynamics node while the terrain waits for its acknowledgements: the
    terrain drops it once its publisher has left the graph, streams the rest to the recorder
    and ends; the recorder records every wheel input and ends too.
    """
    bag = tmp_path / 'bag'
    recorder_argv, dynamics_argv, terrain_argv = _graph(tmp_path, bag, 'fast', duration_s=60.0)
    env = _env()
    with LoggedProcess(recorder_argv, env=env) as recorder, \
            LoggedProcess(dynamics_argv + ['-p', 'idle_reset_s:=0.0'], env=env) as dynamics, \
            LoggedProcess(terrain_argv, env=env) as terrain:
        assert terrain.wait_for_line('paced by the acknowledgements', 120.0), terrain.text
        _wait_recorded(names.SEAT_IMU, 100, terrain, dynamics, recorder)
        dynamics.signal(signal.SIGKILL)      # mid-run: it stops acknowledging
        assert terrain.wait_for_line('consumer /dynamics left the graph', 120.0), terrain.text
        assert terrain.wait(END_TIMEOUT_S) == 0, terrain.text
        assert recorder.wait(END_TIMEOUT_S) == 0, recorder.text
    n = int(60.0 * RATE_HZ)
    assert _stamps(bag, names.absolute(names.WHEEL_INPUTS)) == [
        round(k * 1e9 / RATE_HZ) for k in range(n)]
    # every wheel input, but the dynamics outputs stop at the kill: the bag says so
    assert bag_completeness(bag).state == 'incomplete'
