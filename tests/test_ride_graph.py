"""The ride graph end to end: live outputs equal the offline model; the bag is complete.

The bag is read back with the mcap library (a second reader, independent of rosbags
that wrote it).
"""
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from afv_interfaces import names
from afv_interfaces.names import absolute
from afv_interfaces.qos import STATUS
from afv_ride.graph import run_graph
from afv_ride.run.offline import run_offline
from afv_ride.run.spec import RunSpec

VENV_BIN = Path(sys.executable).parent


def _mcap_messages(bag_dir):
    files = sorted(Path(bag_dir).glob('*.mcap'))
    assert len(files) == 1, files
    out = {}
    with open(files[0], 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            out.setdefault(channel.topic, []).append((schema.name, message.log_time, decoded))
    return out


@pytest.mark.parametrize('executor', ['events', 'single'])
def test_live_graph_equals_offline_model_and_bag_is_complete(tmp_path, executor):
    spec = RunSpec.of(preset='paper', profile='paper-track', speed_kmh=40.0, duration_s=1.5,
                      seat_x_m=0.6)
    bag = tmp_path / 'ride'
    result = run_graph(spec, bag_path=str(bag), executor=executor)
    inputs, offline = run_offline(spec)
    n = len(inputs)
    stamps, seat = result.collector.series('seat')
    np.testing.assert_array_equal((stamps - stamps[0]), np.round(inputs.time * 1e9).astype(int))
    expected = offline.output('seat.acceleration')
    np.testing.assert_allclose(seat, expected, rtol=0, atol=1e-9 * np.abs(expected).max())
    _, head = result.collector.series('head')
    np.testing.assert_allclose(head, offline.output('head.acceleration'), rtol=0,
                               atol=1e-9 * np.abs(expected).max())
    assert result.counters['gaps'] == 0 and result.counters['backwards_stamps'] == 0

    messages = _mcap_messages(bag)
    types = {topic: {m[0] for m in msgs} for topic, msgs in messages.items()}
    assert types[absolute(names.WHEEL_INPUTS)] == {'sensor_msgs/msg/JointState'}
    assert types[absolute(names.SEAT_IMU)] == {'sensor_msgs/msg/Imu'}
    assert types[absolute(names.STATE)] == {'sensor_msgs/msg/JointState'}
    assert len(messages[absolute(names.WHEEL_INPUTS)]) == n
    assert len(messages[absolute(names.SEAT_IMU)]) == n
    assert len(messages[absolute(names.HEAD_IMU)]) == n
    assert len(messages[absolute(names.STATE)]) == n // 10
    from afv_data.bags.completeness import bag_completeness
    mark = bag_completeness(bag)        # a ride bag says it is whole, as an import does
    assert (mark.state, mark.samples_written, mark.samples_expected) == ('complete', n, n)
    wheel_stamps = [d.header.stamp.sec * 10**9 + d.header.stamp.nanosec
                    for _, _, d in messages[absolute(names.WHEEL_INPUTS)]]
    seat_stamps = [d.header.stamp.sec * 10**9 + d.header.stamp.nanosec
                   for _, _, d in messages[absolute(names.SEAT_IMU)]]
    assert wheel_stamps == seat_stamps == sorted(seat_stamps)
    bag_seat = np.array([d.linear_acceleration.z for _, _, d in messages[absolute(names.SEAT_IMU)]])
    np.testing.assert_array_equal(bag_seat, seat)
    # Live ISO 2631-1 figures (streamed in blocks) = the batch figures of the offline run.
    from afv_dynamics.comfort import FIGURE_KEYS, signal_figures
    last = {s.name: {kv.key: kv.value for kv in s.values}
            for s in messages[absolute(names.COMFORT)][-1][2].status}
    batch = signal_figures(expected, spec.sample_rate_hz, weighting='Wk').to_dict()
    seat_live = last['dynamics: ISO 2631-1 Wk seat']
    assert seat_live['weighting'] == 'Wk' and set(FIGURE_KEYS) <= set(seat_live)
    for key in FIGURE_KEYS[:-1]:
        assert float(seat_live[key]) == pytest.approx(batch[key], rel=1e-9), key
    first = messages[absolute(names.WHEEL_INPUTS)][0][2]
    assert list(first.name) == [f'wheel_{i}' for i in range(1, 8)]
    np.testing.assert_allclose(first.position, inputs.displacement[0], atol=1e-15)


def _wait_for_line(proc, text, timeout):
    """Read ``proc``'s output until a line contains ``text``; return the lines read."""
    import selectors
    lines, end = [], time.monotonic() + timeout
    sel = selectors.DefaultSelector()
    sel.register(proc.stdout, selectors.EVENT_READ)
    while time.monotonic() < end:
        if sel.select(timeout=0.2):
            line = proc.stdout.readline().decode()
            lines.append(line)
            if text in line:
                return lines
    raise AssertionError(f'no line with {text!r} within {timeout} s: {lines}')


def _recorder_reports(counts, timeout):
    """Wait until a recorder's /diagnostics status shows at least ``counts`` per topic."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray

    from afv_interfaces.testing import executor_with, ros_context, spin_until
    seen: dict[str, int] = {}

    def on_status(msg):
        for status in msg.status:
            if status.name.endswith(': bag'):
                seen.update({v.key: int(v.value) for v in status.values if v.value.isdigit()})
    with ros_context() as ctx:
        probe = rclpy.create_node('recorder_probe', context=ctx)
        probe.create_subscription(DiagnosticArray, absolute(names.DIAGNOSTICS), on_status,
                                  STATUS)
        with executor_with(ctx, probe) as ex:
            return spin_until(ex, lambda: all(seen.get(t, 0) >= n for t, n in counts.items()),
                              timeout)


def test_graph_as_separate_processes(tmp_path):
    """terrain, dynamics and recorder as three processes, as the README shows."""
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    bag = tmp_path / 'multi'
    recorder = subprocess.Popen(
        [str(VENV_BIN / 'recorder_node'), '--ros-args', '-p', f'bag_path:={bag}',
         '-p', f'topics:=[{absolute(names.WHEEL_INPUTS)},{absolute(names.SEAT_IMU)}]',
         '-p', 'discovery_period_s:=0.1'], env=env, stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT)
    dynamics = subprocess.Popen([str(VENV_BIN / 'dynamics_node'), '--ros-args', '-p',
                                 'idle_reset_s:=0.0'], env=env, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT)
    try:
        # Start the terrain last, once the recorder has found the dynamics node's output;
        # the terrain itself waits until both subscribe to its wheel inputs.
        _wait_for_line(recorder, f'recording {absolute(names.SEAT_IMU)}', 30.0)
        terrain = subprocess.run(
            [str(VENV_BIN / 'terrain_node'), '--ros-args', '-p', 'duration_s:=1.0',
             '-p', 'mode:=realtime', '-p', 'start_delay_s:=0.2', '-p', 'min_subscribers:=2',
             '-p', 'exit_when_done:=true'],
            env=env, capture_output=True, text=True, timeout=60)
        assert terrain.returncode == 0, terrain.stdout + terrain.stderr
        # Stop only once the recorder says (on /diagnostics) that the whole run is written.
        want = {absolute(names.WHEEL_INPUTS): 1000, absolute(names.SEAT_IMU): 1000}
        assert _recorder_reports(want, 60.0), f'recorder never reported {want}'
    finally:
        for proc in (dynamics, recorder):
            proc.send_signal(signal.SIGINT)
        outputs = [proc.communicate(timeout=20)[0].decode() for proc in (dynamics, recorder)]
    assert recorder.returncode == 0, outputs[1]
    messages = _mcap_messages(bag)
    assert len(messages[absolute(names.WHEEL_INPUTS)]) == 1000, outputs
    assert len(messages[absolute(names.SEAT_IMU)]) == 1000, outputs
