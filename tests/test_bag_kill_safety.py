"""A bag is on disk from its first moment: header at creation, schema and channel when a
topic is added, then chunk by chunk; recovery of a bag with no messages gives a valid
empty bag.

What a SIGKILL leaves is what the writer has handed to the operating system: a copy of
the bag directory taken while the writer is still open (nothing flushed since is in it).
The files are checked with a record scan written from the MCAP specification, and the
repaired bags with rosbags and with the mcap library.
"""
from __future__ import annotations

import shutil

import pytest
from afv_data.bags import BagError, BagWriter, recover_bag
from afv_data.bags.messages import imu_bytes, string_bytes
from afv_data.bags.testing import MCAP_MAGIC, mcap_records, messages_in_whole_chunks
from mcap.reader import make_reader
from rosbags.rosbag2 import Reader

from afv_ride.cli.main import main

IMU = 'sensor_msgs/msg/Imu'
STRING = 'std_msgs/msg/String'
HEADER, SCHEMA, CHANNEL, MESSAGE, CHUNK = 0x01, 0x03, 0x04, 0x05, 0x06


def _string(body: bytes, at: int) -> tuple[str, int]:
    n = int.from_bytes(body[at:at + 4], 'little')
    return body[at + 4:at + 4 + n].decode(), at + 4 + n


def _definitions(data: bytes) -> tuple[list[str], list[str]]:
    """Schema names and channel topics written outside chunks."""
    schemas, channels = [], []
    for opcode, body in mcap_records(data):
        if opcode == SCHEMA:
            schemas.append(_string(body, 2)[0])          # id u16, name
        elif opcode == CHANNEL:
            channels.append(_string(body, 4)[0])         # id u16, schema id u16, topic
    return schemas, channels


def _killed_copy(bag, tmp_path, name='killed'):
    """The bag directory as a SIGKILL would leave it now (the writer stays open)."""
    copy = tmp_path / name
    shutil.copytree(bag, copy)
    (copy / f'{bag.name}.mcap').rename(copy / f'{name}.mcap')
    return copy


def _read_both(bag) -> tuple[dict[str, tuple[str, list[bytes]]], list[tuple[str, bytes]]]:
    """rosbags: {topic: (type, [raw])}; mcap library: [(topic, raw)] in file order."""
    with Reader(bag) as reader:
        by_topic = {c.topic: (c.msgtype, []) for c in reader.connections}
        for conn, _, raw in reader.messages():
            by_topic[conn.topic][1].append(bytes(raw))
    (mcap,) = bag.glob('*.mcap')
    with mcap.open('rb') as f:
        mcap_reader = make_reader(f)
        summary = mcap_reader.get_summary()
        topics = sorted(c.topic for c in summary.channels.values())
        listed = [(c.topic, bytes(m.data)) for _, c, m in mcap_reader.iter_messages()]
    assert topics == sorted(by_topic)
    return by_topic, listed


def test_header_is_on_disk_when_the_bag_exists(tmp_path):
    with BagWriter(tmp_path / 'b', custom_data={'run': 'early'}) as writer:
        data = (writer.path / 'b.mcap').read_bytes()
        assert [op for op, _ in mcap_records(data)] == [HEADER]
        killed = _killed_copy(writer.path, tmp_path)
    report = recover_bag(killed)
    assert (report.message_count, report.counts) == (0, {})
    assert _read_both(killed) == ({}, [])
    with Reader(killed) as reader:
        assert reader.message_count == 0


def test_topic_definitions_are_on_disk_when_the_topic_is_added(tmp_path):
    with BagWriter(tmp_path / 'b') as writer:
        writer.add_topic('/seat/imu', IMU)
        writer.add_topic('/note', STRING)
        data = (writer.path / 'b.mcap').read_bytes()
        assert _definitions(data) == ([IMU, STRING], ['/seat/imu', '/note'])
        killed = _killed_copy(writer.path, tmp_path)
    report = recover_bag(killed)
    assert report.counts == {'/seat/imu': 0, '/note': 0}
    assert _read_both(killed) == ({'/seat/imu': (IMU, []), '/note': (STRING, [])}, [])


def test_messages_written_before_a_new_topic_reach_the_disk_first(tmp_path):
    imu = [imu_bytes(1000 + i, float(i), 'crew_seat') for i in range(10)]
    with BagWriter(tmp_path / 'b', chunk_size_bytes=1 << 20) as writer:
        writer.add_topic('/seat/imu', IMU)
        for i, raw in enumerate(imu):
            writer.write('/seat/imu', 1000 + i, raw)
        assert messages_in_whole_chunks((writer.path / 'b.mcap').read_bytes()) == 0   # open chunk
        writer.add_topic('/note', STRING)
        writer.write('/note', 2000, string_bytes('still in the open chunk'))
        data = (writer.path / 'b.mcap').read_bytes()
        assert messages_in_whole_chunks(data) == 10
        assert _definitions(data)[1] == ['/seat/imu', '/note']
        killed = _killed_copy(writer.path, tmp_path)
    assert recover_bag(killed).counts == {'/seat/imu': 10, '/note': 0}
    by_topic, listed = _read_both(killed)
    assert by_topic == {'/seat/imu': (IMU, imu), '/note': (STRING, [])}
    assert listed == [('/seat/imu', raw) for raw in imu]
    # the bag closed normally holds everything, definitions outside chunks or not
    by_topic, listed = _read_both(tmp_path / 'b')
    assert by_topic == {'/seat/imu': (IMU, imu),
                        '/note': (STRING, [string_bytes('still in the open chunk')])}
    assert len(listed) == 11


def test_flush_puts_the_open_chunk_on_disk(tmp_path):
    with BagWriter(tmp_path / 'b', chunk_size_bytes=1 << 20) as writer:
        writer.add_topic('/seat/imu', IMU)
        for i in range(7):
            writer.write('/seat/imu', 1000 + i, imu_bytes(1000 + i, float(i), 'crew_seat'))
        writer.flush()
        assert messages_in_whole_chunks((writer.path / 'b.mcap').read_bytes()) == 7


@pytest.mark.parametrize('content', [b'', MCAP_MAGIC[:5], MCAP_MAGIC], ids=['0-bytes', 'half-magic',
                                                                  'magic-only'])
def test_file_killed_before_its_header_recovers_empty(tmp_path, content):
    bag = tmp_path / 'b'
    bag.mkdir()
    (bag / 'b.mcap').write_bytes(content)
    report = recover_bag(bag)
    assert report.message_count == 0 and report.original_file.read_bytes() == content
    assert _read_both(bag) == ({}, [])


def test_not_an_mcap_file_is_refused_in_one_line(tmp_path, capsys):
    bag = tmp_path / 'b'
    bag.mkdir()
    (bag / 'b.mcap').write_bytes(b'PK\x03\x04 a zip file')
    with pytest.raises(BagError, match=r'b\.mcap: not an MCAP file'):
        recover_bag(bag)
    assert main(['daq', 'recover', str(bag)]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and 'not an MCAP file' in err and 'Traceback' not in err


def test_recover_cli_says_an_empty_bag_is_empty(tmp_path, capsys):
    with BagWriter(tmp_path / 'b') as writer:
        writer.add_topic('/seat/imu', IMU)
        killed = _killed_copy(writer.path, tmp_path)
    assert main(['daq', 'recover', str(killed)]) == 0
    out = capsys.readouterr().out
    assert 'no messages' in out and '/seat/imu' in out and 'valid empty bag' in out
    assert main(['daq', 'recover', str(killed)]) == 0          # now intact: left alone
    assert 'nothing to do' in capsys.readouterr().out
