"""Bag writer/reader/recovery: round trips checked with rosbags AND the mcap library."""
from __future__ import annotations

import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from afv_data.bags import (
    BagExistsError,
    BagNotFoundError,
    BagTopicError,
    BagTruncatedError,
    BagWriter,
    bag_info,
    read_imu_series,
    read_messages,
    read_series,
    recover_bag,
)
from afv_data.bags.messages import imu_bytes, string_bytes
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

IMU = 'sensor_msgs/msg/Imu'


def _imu_messages(n: int, t0_ns: int = 1_700_000_000_000_000_000):
    """Deterministic test messages: stamp t0 + i ms, accel_z = sin(i)."""
    return [(t0_ns + i * 1_000_000, float(np.sin(i))) for i in range(n)]


def _write_imu_bag(path, n, custom=None, chunk=4096):
    sent = []
    with BagWriter(path, custom_data=custom or {}, chunk_size_bytes=chunk) as writer:
        writer.add_topic('/daq/seat/imu', IMU)
        writer.add_topic('/note', 'std_msgs/msg/String')
        for stamp, z in _imu_messages(n):
            raw = imu_bytes(stamp, z, 'crew_seat')
            writer.write('/daq/seat/imu', stamp + 5, raw)
            sent.append(('/daq/seat/imu', stamp + 5, raw))
        raw = string_bytes('end')
        writer.write('/note', sent[-1][1] + 1, raw)
        sent.append(('/note', sent[-1][1] + 1, raw))
    return sent


def _mcap_file(bag):
    (mcap,) = bag.glob('*.mcap')
    return mcap


def test_round_trip_rosbags_and_mcap_readers(tmp_path):
    bag = tmp_path / 'ride'
    sent = _write_imu_bag(bag, 300, custom={'sensor': 'piezo', 'rate_hz': '1000'})
    # reader 1: rosbags (our read_messages)
    got = [(topic, t, raw) for topic, _, t, raw in read_messages(bag)]
    assert got == sent
    # reader 2: mcap library, decoding the CDR independently
    with _mcap_file(bag).open('rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        decoded = list(reader.iter_decoded_messages())
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
    assert [(c.topic, m.log_time, m.data) for _, c, m, _ in decoded] == sent
    assert {s.name for s, _, _, _ in decoded} == {IMU, 'std_msgs/msg/String'}
    imu = [(m.header.stamp.sec * 10**9 + m.header.stamp.nanosec, m.linear_acceleration.z,
            m.header.frame_id, m.orientation_covariance[0])
           for _, c, _, m in decoded if c.topic == '/daq/seat/imu']
    assert imu == [(s, z, 'crew_seat', -1.0) for s, z in _imu_messages(300)]
    assert 'piezo' in metadata['rosbag2']['serialized_metadata']
    # info and series
    info = bag_info(bag)
    assert info.topics['/daq/seat/imu'].msgtype == IMU
    assert info.topics['/daq/seat/imu'].message_count == 300
    assert info.topics['/note'].message_count == 1
    assert info.custom_data == {'sensor': 'piezo', 'rate_hz': '1000'}
    t, z = read_imu_series(bag, '/daq/seat/imu')
    stamps = np.array([s for s, _ in _imu_messages(300)])
    np.testing.assert_allclose(t, stamps * 1e-9, rtol=0, atol=1e-6)  # float64 at 1.7e9 s
    np.testing.assert_array_equal(z, np.sin(np.arange(300)))
    t2, cov = read_series(bag, '/daq/seat/imu', 'orientation_covariance[0]', stamp='receive')
    np.testing.assert_array_equal(cov, -1.0)
    np.testing.assert_allclose(t2, (stamps + 5) * 1e-9, atol=1e-6, rtol=0)


def test_refuses_to_overwrite(tmp_path):
    bag = tmp_path / 'ride'
    bag.mkdir()
    with pytest.raises(BagExistsError, match=str(bag)):
        BagWriter(bag)


def test_missing_bag(tmp_path):
    with pytest.raises(BagNotFoundError, match='nothing_here'):
        bag_info(tmp_path / 'nothing_here')
    with pytest.raises(BagNotFoundError, match='nothing_here'):
        list(read_messages(tmp_path / 'nothing_here'))


def test_wrong_type_and_missing_topic(tmp_path):
    bag = tmp_path / 'ride'
    _write_imu_bag(bag, 3)
    with pytest.raises(BagTopicError, match=r'/note.*std_msgs/msg/String.*expected sensor_msgs'):
        read_imu_series(bag, '/note')
    with pytest.raises(BagTopicError, match=r'/absent.*not in the bag'):
        read_imu_series(bag, '/absent')
    with pytest.raises(BagTopicError, match='other.*no_such_pkg'):
        with BagWriter(tmp_path / 'other') as writer:
            writer.add_topic('/x', 'no_such_pkg/msg/Thing')


def test_truncated_bag_error_then_recovery_keeps_complete_chunks(tmp_path):
    bag = tmp_path / 'ride'
    sent = _write_imu_bag(bag, 400, custom={'sensor': 'piezo'}, chunk=4096)
    mcap = _mcap_file(bag)
    data = mcap.read_bytes()
    # simulate a kill in the middle of the data section: cut inside the 5th chunk
    # (find chunk record offsets with an independent scan: opcode 0x06 records)
    offsets, pos = [], 8
    while pos < len(data):
        op, length = data[pos], int.from_bytes(data[pos + 1:pos + 9], 'little')
        if op == 0x06:
            offsets.append(pos)
        if op == 0x0F:   # DataEnd
            break
        pos += 9 + length
    assert len(offsets) >= 6
    mcap.write_bytes(data[:offsets[4] + 100])
    (bag / 'metadata.yaml').unlink()
    with pytest.raises(BagTruncatedError, match=str(bag)):
        bag_info(bag)
    report = recover_bag(bag)
    got = [(topic, t, raw) for topic, _, t, raw in read_messages(bag)]
    assert 0 < len(got) < len(sent)
    assert got == sent[:len(got)]             # exactly a prefix, bytes identical
    assert report.chunks_recovered == 4 and report.bytes_lost > 0
    assert report.original_file.exists()      # the damaged file is kept
    with _mcap_file(bag).open('rb') as f:     # and the mcap library reads the repaired file
        n = sum(1 for _ in make_reader(f).iter_messages())
    assert n == len(got)


KILLED_WRITER = textwrap.dedent('''
    import sys, time
    sys.path[:0] = {paths!r}
    from afv_data.bags import BagWriter
    from afv_data.bags.messages import imu_bytes
    writer = BagWriter(sys.argv[1], custom_data={{'run': 'killed'}}, chunk_size_bytes=4096)
    writer.add_topic('/daq/seat/imu', 'sensor_msgs/msg/Imu')
    for i in range(500):
        writer.write('/daq/seat/imu', 1000 + i, imu_bytes(1000 + i, float(i), 'crew_seat'))
    writer.flush()
    for i in range(500, 505):   # these stay in the open chunk and are lost
        writer.write('/daq/seat/imu', 1000 + i, imu_bytes(1000 + i, float(i), 'crew_seat'))
    print('flushed 500', flush=True)
    time.sleep(60)
''')


def test_sigkilled_writer_is_recovered(tmp_path):
    bag = tmp_path / 'killed'
    script = KILLED_WRITER.format(paths=sys.path)
    proc = subprocess.Popen([sys.executable, '-c', script, str(bag)], stdout=subprocess.PIPE,
                            text=True)
    try:
        line = proc.stdout.readline()
        assert line.strip() == 'flushed 500'
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == -signal.SIGKILL
    assert not (bag / 'metadata.yaml').exists()
    report = recover_bag(bag)
    assert report.message_count == 500
    got = list(read_messages(bag))
    assert [raw for *_, raw in got] == [imu_bytes(1000 + i, float(i), 'crew_seat')
                                         for i in range(500)]
    assert [t for _, _, t, _ in got] == list(range(1000, 1500))
    assert bag_info(bag).custom_data == {'run': 'killed'}
    assert recover_bag(bag).already_complete
