"""The bag code on public library APIs only, checked against independent oracles.

* ``metadata.yaml``, the channels' QoS text, the schemas and the ``rosbag2`` metadata
  record against what rosbags' own (public) ``rosbag2.Writer`` writes for the same bag;
* the MCAP records built with numpy against the mcap library's serialisation; every
  chunk's CRC and the summary CRC against ``zlib.crc32`` of the bytes (MCAP spec layout);
* a damaged plain (uncompressed) chunk refused when read and when recovered, never read
  as altered messages;
* the CDR field places derived from the type store against ``deserialize_cdr`` for
  every numeric field of the message types read so (and the fast path really taken);
* QoS profiles: rosbag2's text (versions 4-9) read back to the profiles written.
"""
from __future__ import annotations

import shutil
import struct
import zlib

import numpy as np
import pytest
from afv_data.bags import BagError, BagTruncatedError, BagWriter, read_messages, recover_bag
from afv_data.bags.cdr_fields import field_layout, gather, members
from afv_data.bags.mcap_writer import message_index_record, message_records
from afv_data.bags.messages import imu_bytes, string_bytes
from afv_data.bags.qos import parse_qos, qos_text
from afv_data.bags.reader import BagReader, iter_series_blocks
from afv_data.bags.testing import (
    DISCOVERED_DATA_QOS,
    PARAMETER_EVENTS_QOS,
    ROSOUT_QOS,
    foxy_qos,
    mcap_records,
)
from afv_data.bags.testing import qos_text as rosbag2_qos_text
from afv_data.bags.writer import jazzy_typestore
from mcap.data_stream import RecordBuilder
from mcap.reader import make_reader
from mcap.records import Message, MessageIndex
from mcap.stream_reader import StreamReader, breakup_chunk
from rosbags.interfaces import QosDurability, QosHistory
from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer

IMU = 'sensor_msgs/msg/Imu'
LOG = 'rcl_interfaces/msg/Log'
STRING = 'std_msgs/msg/String'
CHUNK, FOOTER = 0x06, 0x02


def _content(n: int = 1500):
    """(topic, type, QoS) and (topic, stamp, raw) of a small bag: three types, one topic
    added after messages, custom data set late.
    """
    topics = [('/seat/imu', IMU, [DISCOVERED_DATA_QOS]),
              ('/rosout', LOG, [ROSOUT_QOS, DISCOVERED_DATA_QOS]), ('/note', STRING, [])]
    sent = [('/seat/imu', 10**9 + i * 10**6, imu_bytes(10**9 + i * 10**6, 0.1 * i, 'seat'))
            for i in range(n)]
    sent.append(('/note', 3 * 10**9, string_bytes('late')))
    return topics, sent


def _write_ours(path, compression):
    topics, sent = _content()
    with BagWriter(path, custom_data={'run_metadata': '{"a": 1}', 'odd': 'x: y\n z'},
                   compression=compression) as writer:
        writer.add_topic(*topics[0][:2], offered_qos_profiles=topics[0][2])
        for topic, stamp, raw in sent[:-1]:
            writer.write(topic, stamp, raw)
        for topic, msgtype, qos in topics[1:]:
            writer.add_topic(topic, msgtype, offered_qos_profiles=qos)
        writer.write(*sent[-1])
        writer.set_custom_data('completeness', 'complete')


def _write_rosbags(path, compression):
    """The same bag through rosbags' public writer: the oracle of the layout."""
    topics, sent = _content()
    store = jazzy_typestore()
    writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
    if compression == 'zstd':
        writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
    writer.open()
    for key, value in (('run_metadata', '{"a": 1}'), ('odd', 'x: y\n z')):
        writer.set_custom_data(key, value)
    conns = {topics[0][0]: writer.add_connection(topics[0][0], topics[0][1], typestore=store,
                                                 offered_qos_profiles=topics[0][2])}
    for topic, stamp, raw in sent[:-1]:
        writer.write(conns[topic], stamp, raw)
    for topic, msgtype, qos in topics[1:]:
        conns[topic] = writer.add_connection(topic, msgtype, typestore=store,
                                             offered_qos_profiles=qos)
    writer.write(conns[sent[-1][0]], *sent[-1][1:])
    writer.set_custom_data('completeness', 'complete')
    writer.close()


def _file_parts(bag):
    (mcap,) = bag.glob('*.mcap')
    with mcap.open('rb') as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        channels = sorted((c.topic, c.message_encoding, c.metadata['offered_qos_profiles'],
                           summary.schemas[c.schema_id].name) for c in summary.channels.values())
        schemas = sorted((s.name, s.encoding, bytes(s.data)) for s in summary.schemas.values())
        (record,) = [m for m in reader.iter_metadata() if m.name == 'rosbag2']
        messages = [(c.topic, m.log_time, m.publish_time, m.sequence, bytes(m.data))
                    for _, c, m in reader.iter_messages(log_time_order=False)]
    return channels, schemas, record.metadata, messages


@pytest.mark.parametrize('compression', ['zstd', 'none'])
def test_the_bag_is_the_one_rosbags_writer_writes(tmp_path, compression):
    _write_ours(tmp_path / 'ours' / 'bag', compression)
    _write_rosbags(tmp_path / 'rosbags' / 'bag', compression)
    ours, theirs = tmp_path / 'ours' / 'bag', tmp_path / 'rosbags' / 'bag'
    assert (ours / 'metadata.yaml').read_text() == (theirs / 'metadata.yaml').read_text()
    assert _file_parts(ours) == _file_parts(theirs)
    assert sorted(p.name for p in ours.iterdir()) == sorted(p.name for p in theirs.iterdir())


def test_an_empty_bag_is_the_one_rosbags_writer_writes(tmp_path):
    """No messages: the times rosbag2 and rosbags write for an empty bag (2**63 - 1)."""
    for root, with_topic in (('none', False), ('topic', True)):
        with BagWriter(tmp_path / root / 'ours' / 'bag', compression='none') as writer:
            if with_topic:
                writer.add_topic('/note', STRING)
        theirs = Writer(tmp_path / root / 'rosbags' / 'bag', version=9,
                        storage_plugin=StoragePlugin.MCAP)
        theirs.open()
        if with_topic:
            theirs.add_connection('/note', STRING, typestore=jazzy_typestore())
        theirs.close()
        texts = [(tmp_path / root / who / 'bag' / 'metadata.yaml').read_text()
                 for who in ('ours', 'rosbags')]
        assert texts[0] == texts[1] and '9223372036854775807' in texts[0]


def test_the_channels_name_their_type_hash_as_rosbag2_does(tmp_path):
    _write_ours(tmp_path / 'b', 'zstd')
    store = jazzy_typestore()
    with (tmp_path / 'b' / 'b.mcap').open('rb') as f:
        summary = make_reader(f).get_summary()
    for channel in summary.channels.values():
        msgtype = summary.schemas[channel.schema_id].name
        assert channel.metadata['topic_type_hash'] == store.hash_rihs01(msgtype)


def _library_record(record) -> bytes:
    builder = RecordBuilder()
    record.write(builder)
    return bytes(builder.end())


def test_numpy_records_are_the_mcap_librarys():
    rng = np.random.default_rng(5)
    size = 37
    times = rng.integers(0, 2**62, 50)
    data = rng.integers(0, 256, 50 * size, dtype=np.uint8).tobytes()
    want = b''.join(_library_record(Message(channel_id=7, sequence=0, log_time=int(t),
                                            publish_time=int(t),
                                            data=data[i * size:(i + 1) * size]))
                    for i, t in enumerate(times))
    assert message_records(7, times, data, size) == want
    offsets = rng.integers(0, 2**40, 50).tolist()
    assert message_index_record(3, times.tolist(), offsets) == _library_record(
        MessageIndex(channel_id=3, records=list(zip(times.tolist(), offsets, strict=True))))


@pytest.mark.parametrize('compression', ['zstd', 'none'])
def test_every_chunk_and_the_summary_carry_their_crc(tmp_path, compression):
    _write_ours(tmp_path / 'b', compression)
    data = (tmp_path / 'b' / 'b.mcap').read_bytes()
    chunks = []
    with (tmp_path / 'b' / 'b.mcap').open('rb') as f:
        for record in StreamReader(f, emit_chunks=True).records:
            if type(record).__name__ == 'Chunk':
                chunks.append(record)
                raw = b''.join(_library_record(r) for r in breakup_chunk(record))
                assert record.uncompressed_crc == zlib.crc32(raw) != 0
    assert len(chunks) > 3
    # footer (spec): summary start u64, summary offset start u64, crc u32 of the summary
    # and the footer's bytes before the crc
    footer_at = len(data) - 8 - (9 + 20)
    assert data[footer_at] == FOOTER
    start, _, crc = struct.unpack_from('<QQI', data, footer_at + 9)
    assert crc == zlib.crc32(data[start:footer_at + 9 + 16])
    with (tmp_path / 'b' / 'b.mcap').open('rb') as f:     # the library's own checks
        assert len(list(make_reader(f, validate_crcs=True).iter_messages())) == 1501


def _flip_inside_chunk(file, number: int) -> None:
    data = bytearray(file.read_bytes())
    seen = 0
    pos = 8
    for opcode, body in mcap_records(bytes(data)):
        if opcode == CHUNK:
            seen += 1
            if seen == number:
                data[pos + 9 + len(body) - 20] ^= 0x01     # inside a message's bytes
                break
        pos += 9 + len(body)
    assert seen == number
    file.write_bytes(bytes(data))


def test_a_damaged_plain_chunk_is_refused_not_read_altered(tmp_path):
    _write_ours(tmp_path / 'b', 'none')
    _flip_inside_chunk(tmp_path / 'b' / 'b.mcap', 3)
    _, sent = _content()
    got = []
    with pytest.raises(BagTruncatedError, match=r'reading failed after \d+ messages: '
                                                r'.*[Cc]hecksum') as caught:
        for message in read_messages(tmp_path / 'b'):
            got.append(message)
    assert '\n' not in str(caught.value)
    assert 0 < len(got) < len(sent)
    assert [(t, s, r) for t, _, s, r in got] == sent[:len(got)]


def test_recovery_refuses_a_damaged_chunk_before_the_end(tmp_path):
    with BagWriter(tmp_path / 'b', compression='none', chunk_size_bytes=4096) as writer:
        writer.add_topic('/seat/imu', IMU)
        for i in range(300):
            writer.write('/seat/imu', 10**9 + i, imu_bytes(10**9 + i, 0.1 * i, 'seat'))
        writer.flush()
        shutil.copytree(tmp_path / 'b', tmp_path / 'killed')    # as a SIGKILL leaves it
    (tmp_path / 'killed' / 'b.mcap').rename(tmp_path / 'killed' / 'killed.mcap')
    _flip_inside_chunk(tmp_path / 'killed' / 'killed.mcap', 2)
    with pytest.raises(BagError, match=r'killed\.mcap is damaged before its end: '
                                       r'crc validation failed'):
        recover_bag(tmp_path / 'killed')


# --- CDR field places -------------------------------------------------------------------

#: the message types read field by field (end-of-run figures, compare: Imu), and others
#: with a header, a string in the middle, only fixed fields, several strings
TYPES = [IMU, 'geometry_msgs/msg/Vector3Stamped', 'geometry_msgs/msg/PoseStamped',
         'sensor_msgs/msg/Temperature', 'std_msgs/msg/Float64', 'std_msgs/msg/Int8',
         'geometry_msgs/msg/TwistWithCovarianceStamped', LOG,
         'diagnostic_msgs/msg/KeyValue', 'sensor_msgs/msg/NavSatFix']


def _random_messages(store, msgtype, rng, n=40):
    """``n`` messages of ``msgtype`` with random numbers and strings of every length mod 8."""
    def value(node, arg, i):
        if node == 1:
            kind = arg[0]
            if kind in ('string', 'wstring'):
                return 'x' * ((i * 3) % 17)
            if kind == 'bool':
                return bool(rng.integers(2))
            if kind.startswith('float'):
                return float(np.float32(rng.normal()) if kind == 'float32' else rng.normal())
            info = np.iinfo(np.dtype(kind.replace('byte', 'uint8').replace('char', 'uint8')
                                     .replace('octet', 'uint8')))
            return int(rng.integers(info.min, info.max, endpoint=True))
        if node == 2:
            return build(arg, i)
        if node == 3:
            (sub_node, sub_arg), length = arg
            if sub_node == 1 and sub_arg[0] not in ('string', 'wstring', 'bool'):
                kind = sub_arg[0].replace('byte', 'uint8').replace('char', 'uint8')
                return np.array([value(sub_node, sub_arg, i) for _ in range(length)],
                                dtype=kind.replace('octet', 'uint8'))
            return [value(sub_node, sub_arg, i) for _ in range(length)]
        return []               # sequences: empty

    def build(name, i):
        return store.types[name](**{field: value(node, arg, i)
                                    for field, (node, arg) in store.fielddefs[name][1]})
    return [build(msgtype, i) for i in range(n)]


def _get(msg, path):
    for part in path.replace('[', '.[').split('.'):
        msg = msg[int(part[1:-1])] if part.startswith('[') else getattr(msg, part)
    return msg


@pytest.mark.parametrize('msgtype', TYPES)
def test_field_places_give_what_deserialize_cdr_gives(msgtype):
    store = jazzy_typestore()
    rng = np.random.default_rng(11)
    msgs = _random_messages(store, msgtype, rng)
    raws = [bytes(store.serialize_cdr(m, msgtype)) for m in msgs]
    placed = 0
    for path, kind in members(store, msgtype):
        layout = field_layout(store, msgtype, path)
        if layout is None:
            continue
        placed += 1
        (got,) = gather(raws, [layout])
        assert np.array_equal(gather(raws[:1] * 3, [layout])[0], np.array([got[0]] * 3))
        want = [_get(store.deserialize_cdr(raw, msgtype), path) for raw in raws]
        np.testing.assert_array_equal(got, np.array(want, dtype=kind), err_msg=path)
    assert placed > 0 or msgtype == 'diagnostic_msgs/msg/KeyValue'


def test_the_fields_the_figures_read_have_a_place_and_others_have_none():
    store = jazzy_typestore()
    for field in ('linear_acceleration.x', 'linear_acceleration.y', 'linear_acceleration.z',
                  'header.stamp.sec', 'header.stamp.nanosec', 'orientation_covariance[0]'):
        assert field_layout(store, IMU, field) is not None, field
    for msgtype, field in ((IMU, 'header.frame_id'), (LOG, 'line'), (IMU, 'nope'),
                           (IMU, 'linear_acceleration'), ('no/msg/Such', 'x')):
        assert field_layout(store, msgtype, field) is None, (msgtype, field)


def test_big_endian_or_short_messages_have_no_place():
    store = jazzy_typestore()
    layout = field_layout(store, IMU, 'linear_acceleration.z')
    raw = imu_bytes(10**9, 1.5, 'seat')
    msg = store.deserialize_cdr(raw, IMU)
    assert gather([raw, bytes(store.serialize_cdr(msg, IMU, little_endian=False))],
                  [layout]) is None
    assert gather([raw, raw[:40]], [layout]) is None
    assert gather([raw[:40]] * 2, [layout]) is None
    assert gather([raw[:3]], [layout]) is None
    assert gather([raw], [layout])[0].tolist() == [1.5]
    # one length, strings of two lengths (the padding after them evens it out)
    a, b = imu_bytes(10**9, 2.5, 'a'), imu_bytes(10**9, 3.5, 'abc')
    assert len(a) == len(b)
    assert gather([a, b, a], [layout])[0].tolist() == [2.5, 3.5, 2.5]


def test_the_series_of_an_imu_topic_are_read_without_deserialising(tmp_path, monkeypatch):
    with BagWriter(tmp_path / 'b') as writer:
        writer.add_topic('/seat/imu', IMU)
        for i in range(100):
            writer.write('/seat/imu', 10**9 + i, imu_bytes(2 * 10**9 + i, 0.5 * i, 's' * i))

    def refused(self, raw, msgtype):
        raise AssertionError('deserialised')
    monkeypatch.setattr(BagReader, 'deserialize', refused)
    for stamp in ('header', 'receive'):
        (block,) = iter_series_blocks(tmp_path / 'b', ['/seat/imu'], 'linear_acceleration.z',
                                      stamp=stamp)
        assert block.values.tolist() == [0.5 * i for i in range(100)]
        offset = 2 * 10**9 if stamp == 'header' else 10**9
        assert block.stamps_ns.tolist() == [offset + i for i in range(100)]


# --- QoS ----------------------------------------------------------------------------------

@pytest.mark.parametrize('version', [4, 8, 9])
def test_qos_text_of_every_metadata_version_reads_back(version):
    profiles = [ROSOUT_QOS, PARAMETER_EVENTS_QOS, DISCOVERED_DATA_QOS]
    assert parse_qos(rosbag2_qos_text(profiles, version)) == profiles
    assert parse_qos(rosbag2_qos_text([foxy_qos(ROSOUT_QOS)], version)) == [
        foxy_qos(ROSOUT_QOS)]
    assert parse_qos(qos_text(profiles)) == profiles


def test_unknown_qos_names_read_as_unknown_and_malformed_text_is_refused():
    text = rosbag2_qos_text([ROSOUT_QOS], 9).replace('keep_last', 'keep_some').replace(
        'transient_local', '17')
    (qos,) = parse_qos(text)
    assert qos.history == QosHistory.UNKNOWN and qos.durability == QosDurability.UNKNOWN
    assert parse_qos('') == [] and qos_text([]) == '[]'
    with pytest.raises(ValueError, match='not a list of QoS profiles'):
        parse_qos('- depth: 3')
