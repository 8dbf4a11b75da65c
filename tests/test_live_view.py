"""Live view of the running graph over the Foxglove WebSocket protocol.

A plain ``websockets`` client (:mod:`afv_ride.live.testing`) speaks the protocol as the
Foxglove app does. Oracles: the bag the same run recorded (read with the mcap library), the
offline batch model, and the messages this test publishes itself; payloads are decoded with
rosbags and with mcap_ros2 using the schema the server advertised.
"""
import json
import math
import os
import re
import signal
import sys
import threading
from pathlib import Path

import numpy as np
import pytest
from afv_data.bags import jazzy_typestore
from mcap.reader import make_reader
from mcap.records import Schema as McapSchema
from mcap_ros2.decoder import DecoderFactory

from afv_interfaces import names
from afv_interfaces.names import absolute
from afv_interfaces.qos import CLOCK_QOS, SIMULATION_CHAIN
from afv_interfaces.testing import (
    LoggedProcess,
    bound_sockets,
    executor_with,
    ros_context,
    spin_until,
)
from afv_ride.live import LiveServer
from afv_ride.live.testing import FoxgloveTestClient

pytestmark = pytest.mark.ros

VENV_BIN = Path(sys.executable).parent
IMU = 'sensor_msgs/msg/Imu'


def _env() -> dict[str, str]:
    return dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', PYTHONUNBUFFERED='1',
                MPLBACKEND='Agg')


def _bag_messages(bag_dir) -> dict[str, list[tuple[int, bytes]]]:
    """(log time, CDR bytes) per topic, in file order."""
    files = sorted(Path(bag_dir).glob('*.mcap'))
    assert len(files) == 1, files
    out: dict[str, list[tuple[int, bytes]]] = {}
    with open(files[0], 'rb') as f:
        for _, channel, message in make_reader(f).iter_messages():
            out.setdefault(channel.topic, []).append((message.log_time, bytes(message.data)))
    return out


def _stamp_ns(msg) -> int:
    return msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec


def _decoder(advertised: dict):
    schema = McapSchema(id=1, name=advertised['schemaName'], encoding=advertised['schemaEncoding'],
                        data=advertised['schema'].encode())
    return DecoderFactory().decoder_for(advertised['encoding'], schema)


def test_ride_live_serves_the_seat_acceleration_the_bag_records(tmp_path):
    """``afv-ride ride --live``: a client subscribes to the seat acceleration; what it gets
    is, message for message, what the bag of the same run holds.
    """
    bag = tmp_path / 'ride'
    argv = [VENV_BIN / 'afv-ride', 'ride', '--live', '--live-port', '0', '--live-wait',
            '--duration-s', '2', '--record', bag, '--json']
    with LoggedProcess(argv, env=_env()) as ride:
        line = ride.wait_for_line(r'live view: ws://127\.0\.0\.1:\d+', timeout=120.0)
        assert line, ride.text
        url = re.search(r'ws://127\.0\.0\.1:\d+', line)[0]
        port = int(url.rsplit(':', 1)[1])
        listening = [s for s in bound_sockets(ride.pid) if s.protocol.startswith('tcp')
                     and s.port == port]
        assert listening and all(s.loopback for s in listening), listening
        with FoxgloveTestClient(url) as client:
            assert client.wait_for_channels([absolute(names.SEAT_IMU)], timeout=60.0), client.got
            client.subscribe([absolute(names.SEAT_IMU)])
            # --live-wait: the ride starts once the subscription is in place
            assert client.read_until(
                lambda got: got.messages.get(absolute(names.SEAT_IMU)), 120.0), ride.text
            assert client.read_until(lambda got: got.closed, 120.0), 'server did not close'
        assert ride.wait(timeout=120.0) == 0, ride.text
    result = json.loads(ride.stdout)
    advertised = client.got.channels[absolute(names.SEAT_IMU)]
    assert (advertised['encoding'], advertised['schemaEncoding'], advertised['schemaName']) \
        == ('cdr', 'ros2msg', IMU)
    received = client.messages(absolute(names.SEAT_IMU))
    recorded = _bag_messages(bag)
    store = jazzy_typestore()
    by_stamp = {_stamp_ns(store.deserialize_cdr(data, IMU)): data
                for _, data in recorded[absolute(names.SEAT_IMU)]}
    decode = _decoder(advertised)
    for _, data in received:
        msg = store.deserialize_cdr(data, IMU)
        assert by_stamp[_stamp_ns(msg)] == data          # the bytes of the wire, unchanged
        # the app's decoder (ros2msg schema + CDR) reads the same value
        assert decode(data).linear_acceleration.z == msg.linear_acceleration.z
    # Lossy by design, but a client that keeps up gets the run: report what it got
    assert 0 < len(received) <= result['live_view']['messages_sent'][absolute(names.SEAT_IMU)]
    stamps = [_stamp_ns(store.deserialize_cdr(d, IMU)) for _, d in received]
    assert stamps == sorted(stamps)
    assert stamps[0] == min(by_stamp)        # --live-wait: served from the first sample on
    # the layout's comfort panels select statuses the run publishes
    layout = json.loads((Path(__file__).resolve().parents[1] / 'docs' / 'foxglove'
                         / 'afv_ride_layout.json').read_text())
    comfort = store.deserialize_cdr(recorded[absolute(names.COMFORT)][-1][1],
                                    'diagnostic_msgs/msg/DiagnosticArray')
    published = {(st.hardware_id, st.name) for st in comfort.status}
    selected = {(c['selectedHardwareId'], c['selectedName'])
                for c in layout['configById'].values()
                if c.get('topicToRender') == absolute(names.COMFORT)}
    assert selected and selected <= published, (selected, published)
    # the time axis: the server sent the graph's /clock (fast mode: simulation time)
    clock = {int.from_bytes(d[4:8], 'little', signed=True) * 10**9
             + int.from_bytes(d[8:12], 'little') for _, d in recorded[absolute(names.CLOCK)]}
    assert clock & set(client.got.times), (sorted(clock)[:5], client.got.times[:5])


def _stalled_client(url: str, subscribed: threading.Event, finished: threading.Event,
                    wanted: list[str], failures: list[str]) -> None:
    """Subscribe to ``wanted`` and then never read again, until ``finished``."""
    try:
        client = FoxgloveTestClient(url, receive_buffer_bytes=4096)
        if not client.wait_for_channels(wanted, timeout=120.0):
            failures.append(f'channels not advertised: {sorted(client.got.channels)}')
            return
        client.subscribe(sorted(t for t, c in client.got.channels.items()
                                if c['id'] not in client.got.unadvertised))
        subscribed.set()
        finished.wait(600.0)
        client.ws.socket.close()        # vanishes without a close handshake
    except Exception as exc:            # reported by the test, not lost in the thread
        failures.append(repr(exc))
    finally:
        subscribed.set()


def test_a_viewer_that_never_reads_does_not_change_the_bag(tmp_path):
    """The same ride twice, the second served to a client that subscribes to every topic it
    is offered and never reads: the simulation topics of both bags are byte for byte equal,
    and equal to the offline batch model, though far more was sent than any buffer holds.
    """
    from afv_ride.graph import run_graph
    from afv_ride.run.offline import run_offline
    from afv_ride.run.spec import RunSpec
    with open('/proc/sys/net/ipv4/tcp_wmem') as f:
        send_buffer_max = int(f.read().split()[2])
    # seat + head Imu alone are ~0.6 MB per simulated second: twice the kernel's buffers
    duration = max(8.0, math.ceil(2 * (send_buffer_max + 2**20) / 6e5))
    spec = RunSpec.of(duration_s=duration)
    plain = run_graph(spec, bag_path=str(tmp_path / 'plain'))
    wanted = [absolute(names.SEAT_IMU), absolute(names.HEAD_IMU), absolute(names.STATE),
              absolute(names.BODY_ACCELERATIONS)]
    subscribed, finished, failures = threading.Event(), threading.Event(), []
    with LiveServer('127.0.0.1', 0, message_backlog_size=16) as live:
        client = threading.Thread(target=_stalled_client, daemon=True,
                                  args=(live.url, subscribed, finished, wanted, failures))
        client.start()
        try:
            served = run_graph(spec, bag_path=str(tmp_path / 'served'), live=live,
                               live_wait=True)
        finally:
            finished.set()
            client.join(30.0)
    assert not failures, failures
    assert plain.complete and served.complete
    # every sample was handed to the server while the client was subscribed ...
    samples = int(round(duration * spec.sample_rate_hz))
    assert served.live[absolute(names.SEAT_IMU)] == served.live[absolute(names.HEAD_IMU)] == samples
    a, b = _bag_messages(plain.bag_path), _bag_messages(served.bag_path)
    sent = sum(len(a[t][0][1]) * served.live.get(t, 0) for t in wanted)
    assert sent > 2 * send_buffer_max          # ... far more than the socket could hold
    assert set(a) == set(b)
    # /clock goes with the flow control's batches, /diagnostics (the recorder's counts on a
    # steady timer, the dynamics node's) with the wall clock: timing, by nature
    for topic in set(a) - {absolute(names.CLOCK), absolute(names.DIAGNOSTICS)}:
        assert a[topic] == b[topic], f'{topic}: messages, bytes or log times differ'
    _, offline = run_offline(spec)
    seat = np.array([jazzy_typestore().deserialize_cdr(d, IMU).linear_acceleration.z
                     for _, d in b[absolute(names.SEAT_IMU)]])
    expected = offline.output('seat.acceleration')
    np.testing.assert_allclose(seat, expected, rtol=0, atol=1e-9 * np.abs(expected).max())


def test_live_view_executable_serves_topics_of_other_processes():
    """``live_view`` in its own process: a topic and /clock published here reach a client,
    the payloads as published, the time axis on /clock; SIGINT ends it with status 0.
    """
    import rclpy
    from rclpy.serialization import deserialize_message
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Imu

    argv = [VENV_BIN / 'live_view', '--ros-args', '-p', 'port:=0',
            '-p', 'discovery_period_s:=0.2']
    with LoggedProcess(argv, env=_env()) as view, ros_context() as ctx:
        line = view.wait_for_line(r'serving ws://127\.0\.0\.1:\d+', timeout=120.0)
        assert line, view.text
        url = re.search(r'ws://127\.0\.0\.1:\d+', line)[0]
        node = rclpy.create_node('live_view_probe', context=ctx)
        imu_pub = node.create_publisher(Imu, '/live_test/imu', SIMULATION_CHAIN)
        clock_pub = node.create_publisher(Clock, absolute(names.CLOCK), CLOCK_QOS)
        published, clocks = [], []

        def tick() -> None:
            k = len(published)
            msg = Imu()
            msg.header.stamp.sec, msg.header.stamp.nanosec = 3, 1_000_000 * k
            msg.linear_acceleration.z = 0.5 * k
            imu_pub.publish(msg)
            published.append(msg)
            clocks.append(3 * 10**9 + 1_000_000 * k)
            clock_pub.publish(Clock(clock=msg.header.stamp))
        node.create_timer(0.01, tick)
        with executor_with(ctx, node) as ex, FoxgloveTestClient(url) as client:
            client.read_in_background()
            assert spin_until(ex, lambda: {'/live_test/imu', absolute(names.CLOCK)}
                              <= set(client.got.channels), timeout=60.0), client.got.channels
            client.subscribe(['/live_test/imu'])
            assert spin_until(ex, lambda: len(client.messages('/live_test/imu')) >= 20,
                              timeout=60.0), view.text
            assert spin_until(ex, lambda: set(clocks) & set(client.got.times), timeout=30.0)
            view.signal(signal.SIGINT)
            assert view.wait(timeout=60.0) == 0, view.text
            assert client.wait_closed(30.0)
    advertised = client.got.channels['/live_test/imu']
    assert (advertised['schemaName'], advertised['encoding']) == (IMU, 'cdr')
    by_stamp = {m.header.stamp.nanosec: m.linear_acceleration.z for m in published}
    for _, data in client.messages('/live_test/imu'):
        msg = deserialize_message(data, Imu)
        assert by_stamp[msg.header.stamp.nanosec] == msg.linear_acceleration.z
        assert _decoder(advertised)(data).linear_acceleration.z == msg.linear_acceleration.z
