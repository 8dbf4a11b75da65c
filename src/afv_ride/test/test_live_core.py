"""Live view core (no ROS): schemas, the time axis, the Foxglove WebSocket server.

Oracles: rosbags serializes the messages and mcap_ros2 decodes them with the advertised
schema (a second, independent implementation of ros2msg + CDR); the protocol frames are
parsed by a plain ``websockets`` client (:mod:`afv_ride.live.testing`), not by the SDK.
"""
import json
import re
import socket
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from mcap.records import Schema as McapSchema
from mcap_ros2.decoder import DecoderFactory
from rosbags.typesys import Stores, get_typestore
from rosbags.typesys.base import Nodetype
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from afv_interfaces import names
from afv_interfaces.names import absolute
from afv_ride.live import (
    SUBPROTOCOL,
    LiveClock,
    LiveServer,
    LiveViewError,
    clock_ns_from_cdr,
    message_definition,
)
from afv_ride.live.testing import FoxgloveTestClient

STORE = get_typestore(Stores.ROS2_JAZZY)


def _imu_cdr(k: int) -> bytes:
    types = STORE.types
    header = types['std_msgs/msg/Header'](
        stamp=types['builtin_interfaces/msg/Time'](sec=k, nanosec=1000 * k), frame_id='crew_seat')
    vec = types['geometry_msgs/msg/Vector3']
    msg = types['sensor_msgs/msg/Imu'](
        header=header, orientation=types['geometry_msgs/msg/Quaternion'](x=0, y=0, z=0, w=1),
        orientation_covariance=np.full(9, -1.0), angular_velocity=vec(x=0, y=0, z=0),
        angular_velocity_covariance=np.zeros(9), linear_acceleration=vec(x=0, y=0, z=0.25 * k),
        linear_acceleration_covariance=np.zeros(9))
    return bytes(STORE.serialize_cdr(msg, 'sensor_msgs/msg/Imu'))


def _wait(condition, timeout: float) -> bool:
    end = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > end:
            return False
        time.sleep(0.01)
    return True


def _decode(schema_name: str, schema_text: str, data: bytes):
    schema = McapSchema(id=1, name=schema_name, encoding='ros2msg', data=schema_text.encode())
    return DecoderFactory().decoder_for('cdr', schema)(data)


def test_definition_decodes_the_wire_bytes_with_a_second_implementation():
    text = message_definition('sensor_msgs/msg/Imu')
    assert text.startswith('std_msgs/Header header\n')
    assert '=' * 80 + '\nMSG: geometry_msgs/Vector3\n' in text     # dependencies concatenated
    decoded = _decode('sensor_msgs/msg/Imu', text, _imu_cdr(7))
    assert decoded.linear_acceleration.z == 1.75
    assert (decoded.header.stamp.sec, decoded.header.frame_id) == (7, 'crew_seat')


def test_definition_of_a_type_only_an_installed_msg_file_knows(tmp_path):
    (tmp_path / 'share/ride_extra/msg').mkdir(parents=True)
    (tmp_path / 'share/ride_parts/msg').mkdir(parents=True)
    (tmp_path / 'share/ride_extra/msg/Sample.msg').write_text(
        'std_msgs/Header header\nride_parts/Pair pair\n')
    (tmp_path / 'share/ride_parts/msg/Pair.msg').write_text('float64 a\nint32 b\n')
    text = message_definition('ride_extra/msg/Sample', prefixes=[tmp_path])
    assert text.startswith('std_msgs/Header header\nride_parts/Pair pair\n')
    assert '\nMSG: ride_parts/Pair\nfloat64 a\nint32 b' in text
    with pytest.raises(LiveViewError, match=r'ride_extra/msg/Nothing: no message definition'):
        message_definition('ride_extra/msg/Nothing', prefixes=[tmp_path])


@pytest.mark.parametrize('little_endian', [True, False])
def test_clock_time_from_its_cdr_bytes(little_endian):
    types = STORE.types
    msg = types['rosgraph_msgs/msg/Clock'](
        clock=types['builtin_interfaces/msg/Time'](sec=12, nanosec=345_000_001))
    data = bytes(STORE.serialize_cdr(msg, 'rosgraph_msgs/msg/Clock', little_endian=little_endian))
    assert clock_ns_from_cdr(data) == 12_345_000_001
    with pytest.raises(ValueError, match='not a CDR rosgraph_msgs/Clock'):
        clock_ns_from_cdr(data[:8])


def test_time_axis_follows_clock_then_falls_back_to_the_wall_clock():
    steady = [100.0]
    live = LiveClock(clock_timeout_s=1.0, min_interval_s=0.02, steady=lambda: steady[0],
                     wall_ns=lambda: 1_700_000_000_000_000_000)
    assert live.on_clock(5_000_000) == 5_000_000 and live.graph_ns == 5_000_000
    steady[0] += 0.005
    assert live.on_clock(6_000_000) is None          # throttled: within 20 ms of the last
    assert live.graph_ns == 6_000_000                # but the log time follows /clock
    steady[0] += 0.05
    assert live.tick() == 6_000_000                  # the trailing value goes out
    assert live.tick() is None                       # nothing new
    steady[0] += 1.5                                 # /clock stopped: the wall clock
    assert live.tick() == 1_700_000_000_000_000_000 and live.graph_ns is None


def test_server_speaks_the_foxglove_protocol_on_a_free_loopback_port():
    with LiveServer('127.0.0.1', 0) as live:
        assert live.port > 0 and live.url == f'ws://127.0.0.1:{live.port}'
        channel = live.advertise('/dynamics/seat/imu', 'sensor_msgs/msg/Imu')
        assert live.advertise('/dynamics/seat/imu', 'sensor_msgs/msg/Imu') is channel
        with FoxgloveTestClient(live.url) as client:
            assert client.ws.subprotocol == SUBPROTOCOL
            assert client.wait_for_channels(['/dynamics/seat/imu']), client.got
            assert 'time' in client.got.server_info['capabilities']
            advertised = client.got.channels['/dynamics/seat/imu']
            assert (advertised['encoding'], advertised['schemaEncoding'],
                    advertised['schemaName']) == ('cdr', 'ros2msg', 'sensor_msgs/msg/Imu')
            client.subscribe(['/dynamics/seat/imu'])
            # the subscription reaches the server asynchronously: wait for the evidence
            assert _wait(lambda: live.subscribed_topics() == {'/dynamics/seat/imu'}, 10.0)
            sent = [_imu_cdr(k) for k in range(5)]
            for k, data in enumerate(sent):
                channel.log(data, log_time=1000 + k)
            live.broadcast_time(4_000_000_000)
            assert client.read_until(lambda got: len(got.messages.get('/dynamics/seat/imu', []))
                                     == 5 and got.times, 10.0), client.got
            got = client.messages('/dynamics/seat/imu')
            assert [t for t, _ in got] == [1000, 1001, 1002, 1003, 1004]
            assert [d for _, d in got] == sent
            assert _decode(advertised['schemaName'], advertised['schema'],
                           got[3][1]).linear_acceleration.z == 0.75
            assert client.got.times == [4_000_000_000]
        # the server closes every connection when it stops
        client = FoxgloveTestClient(live.url)
    assert client.read_until(lambda got: got.closed, 10.0)


def test_server_refuses_the_old_subprotocol_and_bad_ports():
    with LiveServer('127.0.0.1', 0) as live:
        # Lichtblick before 1.22 offers only this one (README "Live view")
        with pytest.raises(InvalidStatus, match='400'):
            connect(live.url, subprotocols=['foxglove.websocket.v1'], open_timeout=10,
                    legacy=True)
        with pytest.raises(LiveViewError, match=rf'--live-port {live.port}: cannot serve the live '
                                                rf'view on 127.0.0.1:{live.port} \(.*in use'):
            LiveServer('127.0.0.1', live.port)
    for port in (-1, 65536, 1.5, True):
        with pytest.raises(LiveViewError, match='port: expected a TCP port 0..65535'):
            LiveServer('127.0.0.1', port, option='port')


def test_a_client_that_never_reads_never_blocks_the_logger():
    """Far more bytes than the client's and the kernel's buffers hold: the server drops."""
    with LiveServer('127.0.0.1', 0, message_backlog_size=16) as live:
        channel = live.advertise('/dynamics/seat/imu', 'sensor_msgs/msg/Imu')
        client = FoxgloveTestClient(live.url, receive_buffer_bytes=4096)
        assert client.wait_for_channels(['/dynamics/seat/imu'])
        client.subscribe(['/dynamics/seat/imu'])
        assert _wait(channel.has_sinks, 10.0)   # subscribed: every message is queued for it
        data = _imu_cdr(1)
        with open('/proc/sys/net/ipv4/tcp_wmem') as f:
            send_buffer_max = int(f.read().split()[2])
        count = 4 * (send_buffer_max + 2 ** 20) // len(data)
        done = threading.Event()

        def flood() -> None:
            for k in range(count):
                channel.log(data, log_time=k)
            done.set()

        thread = threading.Thread(target=flood, daemon=True)
        thread.start()
        thread.join(120.0)
        assert done.is_set(), 'logging blocked on a client that does not read'
        # the connection is still there; the client could read again (what is left of it)
        client.ws.socket.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
        assert client.read_until(lambda got: got.messages.get('/dynamics/seat/imu'), 30.0)
        assert len(client.messages('/dynamics/seat/imu')) < count
        client.close()


# --- the Foxglove layout in the repository ---------------------------------------------------
LAYOUT = Path(__file__).resolve().parents[3] / 'docs' / 'foxglove' / 'afv_ride_layout.json'
#: Types of the graph's topics (docs/ARCHITECTURE.md, "Topics").
TOPIC_TYPES = {absolute(names.SEAT_IMU): 'sensor_msgs/msg/Imu',
               absolute(names.HEAD_IMU): 'sensor_msgs/msg/Imu',
               absolute(names.WHEEL_INPUTS): 'sensor_msgs/msg/JointState',
               absolute(names.BODY_ACCELERATIONS): 'sensor_msgs/msg/JointState',
               absolute(names.COMFORT): 'diagnostic_msgs/msg/DiagnosticArray',
               absolute(names.DIAGNOSTICS): 'diagnostic_msgs/msg/DiagnosticArray'}


def _leaf_type(msgtype: str, path: str) -> str:
    """The type a message path (``linear_acceleration.z``, ``position[3]``) reaches in
    ``msgtype``; KeyError for a field it does not have.
    """
    for part in path.split('.'):
        name, index = re.fullmatch(r'(\w+)(\[\d+\])?', part).groups()
        kind, detail = dict(STORE.fielddefs[msgtype][1])[name]
        if kind in (Nodetype.ARRAY, Nodetype.SEQUENCE):
            assert index is not None, f'{path}: {name} is an array, give an index'
            kind, detail = detail[0]
        msgtype = detail if kind == Nodetype.NAME else detail[0]
    return msgtype


def _panels(node) -> list[str]:
    if isinstance(node, str):
        return [node]
    return _panels(node['first']) + _panels(node['second'])


def test_layout_shows_fields_the_graph_publishes():
    layout = json.loads(LAYOUT.read_text())
    panels = _panels(layout['layout'])
    assert sorted(panels) == sorted(layout['configById'])     # every panel placed once
    kinds = {p.split('!')[0] for p in panels}
    assert kinds == {'Plot', 'DiagnosticStatusPanel', 'DiagnosticSummary'}
    plotted = set()
    for panel in panels:
        config = layout['configById'][panel]
        for series in config.get('paths', []):
            topic, _, path = series['value'].partition('.')
            assert _leaf_type(TOPIC_TYPES[topic], path) == 'float64', series
            assert series['timestampMethod'] == 'headerStamp'   # the samples' own time
            plotted.add(topic)
        if 'topicToRender' in config:
            assert TOPIC_TYPES[config['topicToRender']].endswith('DiagnosticArray')
    assert {absolute(names.SEAT_IMU), absolute(names.HEAD_IMU),
            absolute(names.WHEEL_INPUTS)} <= plotted
    wheels = [s['value'] for s in layout['configById']['Plot!wheels']['paths']]
    assert wheels == [f'{absolute(names.WHEEL_INPUTS)}.position[{i}]' for i in range(7)]
