"""zstd chunks: written by default, read by rosbags and by the mcap library (a second
reader, with its own zstd decoder), laid out as rosbag2's MCAP presets write them, and
recovered chunk by chunk after a kill.

What a chunk holds is checked with a record scan written from the MCAP specification
(``afv_data.bags.testing.mcap_records``), independent of both readers.
"""
from __future__ import annotations

import shutil
import struct

import numpy as np
import pytest
from afv_data.bags import (
    BagError,
    BagTruncatedError,
    BagWriter,
    read_messages,
    read_series,
    recover_bag,
)
from afv_data.bags.messages import imu_bytes, string_bytes
from afv_data.bags.reader import iter_series_blocks
from afv_data.bags.testing import (
    Rosbag2Topic,
    mcap_records,
    messages_in_whole_chunks,
    write_rosbag2_bag,
)
from afv_data.bags.writer import jazzy_typestore
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.rosbag2 import Reader
from ruamel.yaml import YAML

IMU = 'sensor_msgs/msg/Imu'
STRING = 'std_msgs/msg/String'
CHUNK = 0x06


def _chunk_compressions(mcap_file) -> list[str]:
    """The compression name of every chunk record in the file (MCAP spec layout)."""
    names = []
    for opcode, body in mcap_records(mcap_file.read_bytes()):
        if opcode == CHUNK:
            length = struct.unpack_from('<I', body, 28)[0]
            names.append(body[32:32 + length].decode())
    return names


def _messages(n: int) -> list[tuple[str, int, bytes]]:
    out = []
    for i in range(n):
        stamp = 10**9 + i * 10**6
        out.append(('/seat/imu', stamp, imu_bytes(stamp, np.sin(0.01 * i), 'crew_seat')))
        if i % 50 == 0:
            out.append(('/note', stamp, string_bytes(f'note {i}')))
    return out


def _write(path, messages, **options) -> None:
    with BagWriter(path, **options) as writer:
        writer.add_topic('/seat/imu', IMU)
        writer.add_topic('/note', STRING)
        for topic, stamp, raw in messages:
            writer.write(topic, stamp, raw)


def _both_readers(bag) -> tuple[list[tuple[str, int, bytes]], list[tuple[str, int, bytes]]]:
    with Reader(bag) as reader:
        by_rosbags = [(c.topic, t, bytes(raw)) for c, t, raw in reader.messages()]
    (mcap,) = bag.glob('*.mcap')
    with mcap.open('rb') as f:
        decoded = list(make_reader(f, decoder_factories=[DecoderFactory()])
                       .iter_decoded_messages())
    by_mcap = [(c.topic, m.log_time, bytes(m.data)) for _, c, m, _ in decoded]
    seat = [d.linear_acceleration.z for _, c, _, d in decoded if c.topic == '/seat/imu']
    assert seat == [np.sin(0.01 * i) for i in range(len(seat))]     # decoded, not just bytes
    return by_rosbags, by_mcap


def test_chunks_are_zstd_by_default_and_both_readers_read_every_message(tmp_path):
    sent = _messages(3000)
    _write(tmp_path / 'z', sent)
    _write(tmp_path / 'plain', sent, compression='none')
    (zfile,), (plain_file,) = (tmp_path / 'z').glob('*.mcap'), (tmp_path / 'plain').glob('*.mcap')
    assert set(_chunk_compressions(zfile)) == {'zstd'} and len(_chunk_compressions(zfile)) > 3
    assert set(_chunk_compressions(plain_file)) == {''}
    assert zfile.stat().st_size * 4 < plain_file.stat().st_size
    for bag in (tmp_path / 'z', tmp_path / 'plain'):
        by_rosbags, by_mcap = _both_readers(bag)
        assert by_rosbags == by_mcap == sent
        assert list(read_messages(bag)) == [(t, IMU if t == '/seat/imu' else STRING, s, r)
                                            for t, s, r in sent]
    with (zfile.open('rb')) as f:
        assert {c.compression for c in make_reader(f).get_summary().chunk_indexes} == {'zstd'}


def test_metadata_says_what_rosbag2_writes_for_storage_compression(tmp_path):
    # rosbag2's MCAP presets (zstd_fast, zstd_small) compress inside the storage plugin:
    # metadata.yaml keeps compression_mode/format empty (those are rosbag2's own file or
    # message compression, which a reader would otherwise try to undo)
    _write(tmp_path / 'z', _messages(10))
    info = YAML(typ='safe').load((tmp_path / 'z' / 'metadata.yaml').read_text())
    info = info['rosbag2_bagfile_information']
    assert (info['compression_mode'], info['compression_format']) == ('', '')
    assert info['storage_identifier'] == 'mcap'
    assert info['relative_file_paths'] == ['z.mcap']


def test_an_unknown_compression_is_refused_in_one_line(tmp_path):
    with pytest.raises(BagError, match=r"compression 'lz5' is unknown; expected one of "
                                       r'zstd, none') as caught:
        BagWriter(tmp_path / 'x', compression='lz5')
    assert '\n' not in str(caught.value)
    assert not (tmp_path / 'x').exists()


def test_a_killed_zstd_bag_loses_at_most_its_open_chunk_and_recovers_compressed(tmp_path):
    sent = [m for m in _messages(2000) if m[0] == '/seat/imu']
    bag = tmp_path / 'b'
    with BagWriter(bag) as writer:
        writer.add_topic('/seat/imu', IMU)
        for topic, stamp, raw in sent:
            writer.write(topic, stamp, raw)
        on_disk = messages_in_whole_chunks((bag / 'b.mcap').read_bytes())
        killed = tmp_path / 'killed'            # what a SIGKILL would leave now
        shutil.copytree(bag, killed)
        (killed / 'b.mcap').rename(killed / 'killed.mcap')
    per_chunk = -(-64 * 1024 // (31 + len(sent[0][2])))
    assert len(sent) - per_chunk <= on_disk < len(sent)
    assert set(_chunk_compressions(killed / 'killed.mcap')) == {'zstd'}
    report = recover_bag(killed)
    assert report.counts == {'/seat/imu': on_disk}
    assert set(_chunk_compressions(killed / 'killed.mcap')) == {'zstd'}   # kept compressed
    by_rosbags, by_mcap = _both_readers(killed)
    assert by_rosbags == by_mcap == sent[:on_disk]


def test_a_killed_uncompressed_bag_recovers_uncompressed(tmp_path):
    bag = tmp_path / 'b'
    with BagWriter(bag, compression='none') as writer:
        writer.add_topic('/seat/imu', IMU)
        for topic, stamp, raw in _messages(500):
            if topic == '/seat/imu':
                writer.write(topic, stamp, raw)
        writer.flush()
        killed = tmp_path / 'killed'
        shutil.copytree(bag, killed)
        (killed / 'b.mcap').rename(killed / 'killed.mcap')
    assert recover_bag(killed).counts == {'/seat/imu': 500}
    assert set(_chunk_compressions(killed / 'killed.mcap')) == {''}


def test_write_block_gives_the_same_messages_compressed(tmp_path):
    raws = [imu_bytes(10**9 + i * 10**6, 0.5 * i, 'daq') for i in range(5000)]
    stamps = [10**9 + i * 10**6 for i in range(5000)]
    with BagWriter(tmp_path / 'blk', chunk_size_bytes=512 * 1024) as writer:
        writer.add_topic('/daq/imu', IMU)
        writer.write_block('/daq/imu', stamps, b''.join(raws), len(raws[0]))
    (file,) = (tmp_path / 'blk').glob('*.mcap')
    assert set(_chunk_compressions(file)) == {'zstd'}
    with file.open('rb') as f:
        assert [bytes(m.data) for _, _, m in make_reader(f).iter_messages()] == raws


def test_rosbag2_zstd_preset_bag_is_read_split_and_killed(tmp_path):
    # as `ros2 bag record -s mcap --storage-preset-profile zstd_fast --max-bag-size ...`
    topic = Rosbag2Topic('/seat/imu', IMU)
    sent = [('/seat/imu', 10**9 + i * 10**6, imu_bytes(10**9 + i * 10**6, 0.1 * i, 'seat'))
            for i in range(900)]
    write_rosbag2_bag(tmp_path / 'split', [topic], sent, messages_per_file=400,
                      compression='zstd')
    assert all(set(_chunk_compressions(f)) == {'zstd'}
               for f in (tmp_path / 'split').glob('*.mcap'))
    _, values = read_series(tmp_path / 'split', '/seat/imu', 'linear_acceleration.z')
    assert values.tolist() == [0.1 * i for i in range(900)]
    write_rosbag2_bag(tmp_path / 'killed', [topic], sent, messages_per_file=400,
                      compression='zstd', killed=True)
    report = recover_bag(tmp_path / 'killed')
    assert 800 <= report.counts['/seat/imu'] < 900 and report.reindexed
    _, values = read_series(tmp_path / 'killed', '/seat/imu', 'linear_acceleration.z')
    assert values.tolist() == [0.1 * i for i in range(report.counts['/seat/imu'])]


# --- the block reader ---------------------------------------------------------------------

def _deserialised(bag, topic):
    """(header stamps ns, linear_acceleration.z) by rosbags' own deserialiser."""
    store = jazzy_typestore()
    stamps, values = [], []
    with Reader(bag) as reader:
        for conn, _, raw in reader.messages():
            if conn.topic == topic:
                msg = store.deserialize_cdr(raw, conn.msgtype)
                stamps.append(msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec)
                values.append(msg.linear_acceleration.z)
    return np.array(stamps, dtype=np.int64), np.array(values)


@pytest.mark.parametrize('block', [1, 7, 4096])
def test_series_blocks_equal_the_deserialised_messages(tmp_path, block):
    rng = np.random.default_rng(3)
    store = jazzy_typestore()
    big_endian = None
    with BagWriter(tmp_path / 'b') as writer:
        writer.add_topic('/a', IMU)
        writer.add_topic('/b', IMU)
        for i in range(3000):
            stamp = 7 * 10**9 + i * 999_999
            # frame ids of every length mod 8 (the CDR alignment of the fixed part)
            writer.write('/a', stamp, imu_bytes(stamp, rng.normal(), 'f' * (i % 13)))
            writer.write('/b', stamp, imu_bytes(stamp, rng.normal(), 'crew_seat',
                                                accel_x=1.0, accel_y=2.0))
        msg = store.deserialize_cdr(imu_bytes(9 * 10**9, -4.25, 'be'), IMU)
        big_endian = bytes(store.serialize_cdr(msg, IMU, little_endian=False))
        writer.write('/a', 9 * 10**9, big_endian)
    assert big_endian[:2] == b'\x00\x00'            # plain CDR, big-endian: the slow path
    got: dict[str, list] = {'/a': [], '/b': []}
    for b in iter_series_blocks(tmp_path / 'b', ['/a', '/b'], 'linear_acceleration.z',
                                block_messages=block):
        assert len(b.values) <= block and b.stamps_ns.dtype == np.int64
        got[b.topic].append((b.stamps_ns, b.values))
    for topic in ('/a', '/b'):
        stamps = np.concatenate([s for s, _ in got[topic]])
        values = np.concatenate([v for _, v in got[topic]])
        want_stamps, want_values = _deserialised(tmp_path / 'b', topic)
        np.testing.assert_array_equal(stamps, want_stamps)
        np.testing.assert_array_equal(values, want_values)
    assert -4.25 in np.concatenate([v for _, v in got['/a']])   # the big-endian one
    _, x = read_series(tmp_path / 'b', '/b', 'linear_acceleration.x')
    assert set(x.tolist()) == {1.0}


@pytest.mark.parametrize('where', ['frame_header', 'inside_frame', 'checksum'])
def test_a_damaged_zstd_chunk_fails_in_one_line_after_the_messages_before_it(tmp_path, where):
    sent = [('/seat/imu', 10**9 + i * 10**6, imu_bytes(10**9 + i * 10**6, 0.1 * i, 'seat'))
            for i in range(300)]
    with BagWriter(tmp_path / 'b', chunk_size_bytes=2048) as writer:
        writer.add_topic('/seat/imu', IMU)
        for topic, stamp, raw in sent:
            writer.write(topic, stamp, raw)
    (file,) = (tmp_path / 'b').glob('*.mcap')
    data = bytearray(file.read_bytes())
    pos, chunks = 8, 0
    while True:                 # the 5th chunk: start, end, size, crc, 'zstd', size, frame
        opcode, length = data[pos], int.from_bytes(data[pos + 1:pos + 9], 'little')
        if opcode == CHUNK:
            chunks += 1
            if chunks == 5:
                frame = pos + 9 + 44
                end = pos + 9 + length
                break
        pos += 9 + length
    at = {'frame_header': frame, 'inside_frame': (frame + end) // 2, 'checksum': end - 2}[where]
    data[at] ^= 0xFF            # one byte flipped: the frame checksum or its format catches it
    file.write_bytes(bytes(data))
    got = []
    with pytest.raises(BagTruncatedError, match=r'reading failed after \d+ messages: .*'
                                                r'(Zstandard|zstd)') as caught:
        for message in read_messages(tmp_path / 'b'):
            got.append(message)
    assert '\n' not in str(caught.value)
    assert 0 < len(got) < len(sent)
    assert [(t, s, r) for t, _, s, r in got] == sent[:len(got)]    # unchanged before it
