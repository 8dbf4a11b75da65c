"""Bags shaped the way ``ros2 bag record`` writes them, for tests (no rosbag2 needed).

rosbag2's MCAP storage plugin (``rosbag2_storage_mcap``) and its metadata writer
(``rosbag2_storage/yaml.hpp``, ``qos.cpp``) are imitated here:

* a bag is split over several ``<bag>_<i>.mcap`` files (``--max-bag-size``); each file
  starts with the schemas and channels of *every* topic, registered in a different order
  per file (rosbag2 re-creates them from an unordered map), so channel ids differ from
  file to file;
* channel metadata ``offered_qos_profiles`` (the YAML text of the publishers' QoS) and
  ``topic_type_hash``; schemas ``ros2msg`` with the dependencies appended
  (``===...`` / ``MSG: pkg/Type``); ``logTime == publishTime`` = receive time,
  ``sequence`` 0; a ``rosbag2`` metadata record with ``ROS_DISTRO``; no chunk CRCs;
* ``metadata.yaml`` in versions 4 to 9, emitted in yaml-cpp's style: QoS as a
  double-quoted YAML string with integer enums (versions 4-8) or as a YAML list with
  string enums (version 9), ``files`` from version 5, ``custom_data`` from 6,
  ``type_description_hash`` from 7, ``ros_distro`` from 8.

The QoS profiles are those rosbag2 records for ``/rosout`` (rcl's rosout profile:
reliable, transient local, depth 1000, lifespan 10 s) and ``/parameter_events``
(reliable, volatile, depth 1000), and the one Fast DDS discovery reports for a plain
data publisher (history unknown, depth 0: discovery does not carry them).

Message times are chosen by the caller: many messages may share one receive time
(a recorder whose clock ticks coarsely, or a burst delivered at once).

Why test helpers ship in a production package: the tests of three places use them
(``src/afv_data/test``, ``src/afv_ride/test`` and the workspace's ``tests/``), and a
package's ``test/`` directory is neither installed (``find_packages(exclude=['test'])``)
nor importable from another package's tests, so a module of the package that owns the bag
format is the one place all of them can import (as :mod:`afv_interfaces.testing` is for
node tests). No production code imports it; it needs nothing beyond afv_data's own
dependencies (mcap, rosbags, numpy; zstandard where a test counts zstd chunks).
"""
from __future__ import annotations

import struct
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from mcap.writer import CompressionType, Writer
from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)

from afv_data.bags.writer import jazzy_typestore

ROSOUT_TOPIC = '/rosout'
PARAMETER_EVENTS_TOPIC = '/parameter_events'
LOG_TYPE = 'rcl_interfaces/msg/Log'
PARAMETER_EVENT_TYPE = 'rcl_interfaces/msg/ParameterEvent'

#: RMW_DURATION_INFINITE as rosbag2 writes it since Galactic.
INFINITE = QosTime(9223372036, 854775807)
#: "Infinite" as Fast DDS reported it in Foxy (rosbag2 translates it when reading).
FOXY_FASTRTPS_INFINITE = QosTime(2147483647, 4294967295)


def _qos(history: QosHistory, depth: int, reliability: QosReliability,
         durability: QosDurability, lifespan: QosTime = INFINITE,
         infinite: QosTime = INFINITE) -> Qos:
    return Qos(history, depth, reliability, durability, infinite,
               lifespan if lifespan != INFINITE else infinite, QosLiveliness.AUTOMATIC,
               infinite, False)


#: rcl's rosout publisher profile (``rcl_qos_profile_rosout_default``).
ROSOUT_QOS = _qos(QosHistory.KEEP_LAST, 1000, QosReliability.RELIABLE,
                  QosDurability.TRANSIENT_LOCAL, lifespan=QosTime(10, 0))
#: ``rmw_qos_profile_parameter_events``.
PARAMETER_EVENTS_QOS = _qos(QosHistory.KEEP_LAST, 1000, QosReliability.RELIABLE,
                            QosDurability.VOLATILE)
#: A reliable data publisher as Fast DDS discovery reports it (no history, depth 0).
DISCOVERED_DATA_QOS = _qos(QosHistory.UNKNOWN, 0, QosReliability.RELIABLE,
                           QosDurability.VOLATILE)

#: rosbag2's first metadata version with QoS (Foxy) and its latest (Jazzy).
METADATA_VERSIONS = (4, 5, 6, 7, 8, 9)


def foxy_qos(qos: Qos) -> Qos:
    """``qos`` with the infinite durations written the way Foxy/Fast DDS did."""
    def fix(t: QosTime) -> QosTime:
        return FOXY_FASTRTPS_INFINITE if t == INFINITE else t
    return qos._replace(deadline=fix(qos.deadline), lifespan=fix(qos.lifespan),
                        liveliness_lease_duration=fix(qos.liveliness_lease_duration))


# --- QoS text as yaml-cpp emits it ---------------------------------------------------
def _enum(value, version: int) -> str:
    return str(value.value) if version < 9 else value.name.lower()


def _qos_lines(qos: Qos, version: int) -> list[str]:
    """One profile as the lines of a yaml-cpp block map (no indentation)."""
    def duration(name: str, t: QosTime) -> list[str]:
        return [f'{name}:', f'  sec: {t.sec}', f'  nsec: {t.nsec}']
    return ([f'history: {_enum(qos.history, version)}', f'depth: {qos.depth}',
             f'reliability: {_enum(qos.reliability, version)}',
             f'durability: {_enum(qos.durability, version)}']
            + duration('deadline', qos.deadline) + duration('lifespan', qos.lifespan)
            + [f'liveliness: {_enum(qos.liveliness, version)}']
            + duration('liveliness_lease_duration', qos.liveliness_lease_duration)
            + ['avoid_ros_namespace_conventions: '
               + str(qos.avoid_ros_namespace_conventions).lower()])


def qos_text(profiles: Sequence[Qos], version: int = 9) -> str:
    """``serialize_rclcpp_qos_vector(profiles, version)``: the channel metadata text."""
    if not profiles:
        return ''
    lines: list[str] = []
    for qos in profiles:
        body = _qos_lines(qos, version)
        lines.append('- ' + body[0])
        lines.extend('  ' + line for line in body[1:])
    return '\n'.join(lines)


def _yaml_double_quoted(text: str) -> str:
    return '"' + text.replace('\\', '\\\\').replace('"', '\\"').replace('\n', '\\n') + '"'


# --- messages --------------------------------------------------------------------------
def _time(stamp_ns: int):
    types = jazzy_typestore().types
    return types['builtin_interfaces/msg/Time'](sec=stamp_ns // 1_000_000_000,
                                                nanosec=stamp_ns % 1_000_000_000)


def log_bytes(stamp_ns: int, text: str, *, name: str = 'talker', level: int = 20,
              file: str = 'talker.cpp', function: str = 'on_timer', line: int = 42) -> bytes:
    """CDR of an ``rcl_interfaces/msg/Log`` (what every node publishes on /rosout)."""
    store = jazzy_typestore()
    msg = store.types[LOG_TYPE](stamp=_time(int(stamp_ns)), level=level, name=name, msg=text,
                                file=file, function=function, line=line)
    return bytes(store.serialize_cdr(msg, LOG_TYPE))


def parameter_event_bytes(stamp_ns: int, node: str = '/talker', *, name: str = 'use_sim_time',
                          value: bool = False) -> bytes:
    """CDR of an ``rcl_interfaces/msg/ParameterEvent`` announcing one bool parameter."""
    store = jazzy_typestore()
    types = store.types
    parameter = types['rcl_interfaces/msg/Parameter'](
        name=name, value=types['rcl_interfaces/msg/ParameterValue'](
            type=1, bool_value=value, integer_value=0, double_value=0.0, string_value='',
            byte_array_value=np.zeros(0, np.uint8), bool_array_value=np.zeros(0, bool),
            integer_array_value=np.zeros(0, np.int64),
            double_array_value=np.zeros(0, np.float64), string_array_value=[]))
    msg = types[PARAMETER_EVENT_TYPE](stamp=_time(int(stamp_ns)), node=node,
                                      new_parameters=[parameter], changed_parameters=[],
                                      deleted_parameters=[])
    return bytes(store.serialize_cdr(msg, PARAMETER_EVENT_TYPE))


# --- the bag -------------------------------------------------------------------------
@dataclass(frozen=True)
class Rosbag2Topic:
    """A recorded topic: name, type and the QoS profiles its publishers offered."""

    name: str
    msgtype: str
    offered_qos: tuple[Qos, ...] = (DISCOVERED_DATA_QOS,)
    #: message definition (``ros2msg`` text with dependencies); default from the type store
    definition: str | None = None
    #: what the MCAP channels carry when it differs from ``offered_qos`` (metadata.yaml's):
    #: e.g. a Foxy recording re-indexed later, whose channels keep Foxy's "infinite"
    channel_qos: tuple[Qos, ...] | None = None


@dataclass(frozen=True)
class Rosbag2Bag:
    """What :func:`write_rosbag2_bag` wrote: the truth a test compares a reader with."""

    path: Path
    files: tuple[Path, ...]
    #: ``(topic, receive time ns, CDR bytes)`` in the order they were written
    messages: tuple[tuple[str, int, bytes], ...]
    counts: dict[str, int] = field(default_factory=dict)
    file_counts: tuple[int, ...] = ()
    version: int = 9
    #: the recorder was killed: the last file ends inside a chunk (no summary, no footer)
    killed: bool = False

    def file_messages(self, index: int) -> list[tuple[str, int, bytes]]:
        """The messages written into file ``index``, in write order."""
        start = sum(self.file_counts[:index])
        return list(self.messages[start:start + self.file_counts[index]])

    def messages_on(self, topics: Iterable[str]) -> list[tuple[str, int, bytes]]:
        wanted = set(topics)
        return [m for m in self.messages if m[0] in wanted]


def _definition(topic: Rosbag2Topic) -> str:
    if topic.definition is not None:
        return topic.definition
    text, _ = jazzy_typestore().generate_msgdef(topic.msgtype, ros_version=2)
    return text


def _type_hash(msgtype: str) -> str:
    try:
        return jazzy_typestore().hash_rihs01(msgtype)
    except Exception:  # noqa: BLE001 - a type unknown to the store has no hash here
        return ''


class _SplitFiles:
    """The MCAP files of a bag being written, a new one every ``messages_per_file``."""

    def __init__(self, path: Path, stem: str, topics: Sequence[Rosbag2Topic], *,
                 version: int, messages_per_file: int | None, chunk_size_bytes: int,
                 ros_distro: str, channel_qos_version: int | None, compression: str) -> None:
        self.path, self.stem, self.topics = path, stem, topics
        self.by_name = {t.name: t for t in topics}
        self.version, self.messages_per_file = version, messages_per_file
        self.chunk_size_bytes, self.ros_distro = chunk_size_bytes, ros_distro
        self.channel_qos_version, self.compression = channel_qos_version, compression
        self.written: list[tuple[str, int, bytes]] = []
        self.files: list[Path] = []
        self.file_info: list[tuple[str, int, int, int]] = []      # name, start, duration, count
        self.counts = {t.name: 0 for t in topics}
        self._open()

    def _open(self) -> None:
        index = len(self.files)
        file = self.path / f'{self.stem}_{index}.mcap'
        self.stream = file.open('wb')
        self.writer = Writer(self.stream, chunk_size=self.chunk_size_bytes,
                             compression=CompressionType.ZSTD if self.compression == 'zstd'
                             else CompressionType.NONE, enable_crcs=False)
        self.writer.start(profile='ros2', library='rosbag2 (imitated by afv_data.bags.testing)')
        # rosbag2 re-creates every topic in each new file, in hash-map order: vary it
        order = list(self.topics) if index % 2 == 0 else list(reversed(self.topics))
        self.channels = self._register(order)
        self.files.append(file)
        self.count, self.start, self.end = 0, None, None

    def _register(self, order: Sequence[Rosbag2Topic]) -> dict[str, int]:
        """Schemas and channels of ``order`` in the open file: channel id per topic."""
        schema_ids: dict[str, int] = {}
        channel_ids: dict[str, int] = {}
        version = self.version
        for topic in order:
            if topic.msgtype not in schema_ids:
                schema_ids[topic.msgtype] = self.writer.register_schema(
                    topic.msgtype, 'ros2msg', _definition(topic).encode())
            channel_ids[topic.name] = self.writer.register_channel(
                topic.name, 'cdr', schema_ids[topic.msgtype],
                {'offered_qos_profiles': qos_text(
                    topic.offered_qos if topic.channel_qos is None else topic.channel_qos,
                    self.channel_qos_version or version),
                 'topic_type_hash': _type_hash(topic.msgtype) if version >= 7 else ''})
        return channel_ids

    def close(self) -> None:
        """Finish the open file (metadata record, summary, footer)."""
        self.writer.add_metadata('rosbag2', {'ROS_DISTRO': self.ros_distro})
        self.writer.finish()
        self.stream.close()
        start, end = self.start, self.end
        self.file_info.append((self.files[-1].name, start or 0,
                               (end - start) if start is not None else 0, self.count))

    def add(self, topic: str, t_ns: int, data: bytes, send: list) -> None:
        """One message (``send``: [send time ns] or []), in a new file when this one is full."""
        if topic not in self.by_name:
            raise ValueError(f'message on {topic}, which is not among the topics')
        if self.messages_per_file and self.count >= self.messages_per_file:
            self.close()
            self._open()
        t_ns = int(t_ns)
        self.writer.add_message(self.channels[topic], log_time=t_ns, data=bytes(data),
                                publish_time=int(send[0]) if send else t_ns, sequence=0)
        self.count += 1
        self.start = t_ns if self.start is None else min(self.start, t_ns)
        self.end = t_ns if self.end is None else max(self.end, t_ns)
        self.counts[topic] += 1
        self.written.append((topic, t_ns, bytes(data)))


def _write_stale_metadata(path: Path, version: int, topics: Sequence[Rosbag2Topic],
                          split: _SplitFiles, custom: Mapping[str, str],
                          ros_distro: str) -> None:
    """metadata.yaml as it was at the last split: the files closed before the last one."""
    before = sum(info[3] for info in split.file_info[:-1])
    kept = split.written[:before]
    kept_counts = {t.name: sum(1 for m in kept if m[0] == t.name) for t in topics}
    (path / 'metadata.yaml').write_text(
        _metadata_yaml(version, topics, kept_counts, split.file_info[:-1], kept, custom,
                       ros_distro), 'utf8')


def write_rosbag2_bag(path: str | Path, topics: Sequence[Rosbag2Topic],
                      messages: Iterable[tuple[str, int, bytes]], *, version: int = 9,
                      messages_per_file: int | None = None, chunk_size_bytes: int = 4096,
                      ros_distro: str = 'jazzy', custom_data: Mapping[str, str] | None = None,
                      write_metadata: bool = True, name: str | None = None,
                      channel_qos_version: int | None = None, killed: bool = False,
                      metadata_at_last_split: bool = False,
                      compression: str = 'none') -> Rosbag2Bag:
    """Write a bag directory at ``path`` as ``ros2 bag record`` (MCAP storage) would.

    ``messages`` are ``(topic, receive time ns, CDR bytes[, send time ns])`` in arrival
    order (the send time, MCAP ``publish_time``, defaults to the receive time); a new file
    starts after every ``messages_per_file`` messages (None: one file). ``version`` is the
    metadata.yaml version (4-9); ``channel_qos_version`` the version of the QoS text in the
    channels (default: the same; Jazzy's plugin writes version 9 text whatever the
    metadata). ``write_metadata=False`` leaves metadata.yaml out (files copied without it).
    ``killed``: the recorder was killed while writing the last file, which then ends in the
    middle of a chunk, and there is no metadata.yaml, unless ``metadata_at_last_split``: a
    stale one that lists only the files closed before the last (an index taken at the last
    split). ``name`` is the file stem (default: the directory name). ``compression``:
    ``'zstd'`` compresses the chunks as the plugin's ``zstd_fast``/``zstd_small`` presets do
    (metadata.yaml still says ``compression_mode: ""``: storage-level compression).
    """
    if version not in METADATA_VERSIONS:
        raise ValueError(f'metadata version must be one of {METADATA_VERSIONS}, got {version}')
    path = Path(path)
    path.mkdir(parents=True)
    split = _SplitFiles(path, name or path.name, topics, version=version,
                        messages_per_file=messages_per_file, chunk_size_bytes=chunk_size_bytes,
                        ros_distro=ros_distro, channel_qos_version=channel_qos_version,
                        compression=compression)
    for topic, t_ns, data, *send in messages:
        split.add(topic, t_ns, data, send)
    split.close()
    if killed:
        _cut_inside_last_chunk(split.files[-1])
        if metadata_at_last_split and len(split.files) > 1:
            _write_stale_metadata(path, version, topics, split, custom_data or {}, ros_distro)
    elif write_metadata:
        (path / 'metadata.yaml').write_text(
            _metadata_yaml(version, topics, split.counts, split.file_info, split.written,
                           custom_data or {}, ros_distro), 'utf8')
    return Rosbag2Bag(path, tuple(split.files), tuple(split.written), split.counts,
                      tuple(info[3] for info in split.file_info), version, killed)


def _cut_inside_last_chunk(file: Path) -> None:
    """Cut ``file`` half-way into its last chunk: what a SIGKILL leaves of an open file."""
    data = file.read_bytes()
    pos, chunks = 8, []
    while pos + 9 <= len(data):
        opcode, length = data[pos], int.from_bytes(data[pos + 1:pos + 9], 'little')
        if opcode == 0x06:
            chunks.append((pos, length))
        if opcode == 0x0F:          # data end: the summary follows
            break
        pos += 9 + length
    if not chunks:
        raise ValueError(f'{file}: no chunk to cut into')
    start, length = chunks[-1]
    file.write_bytes(data[:start + 9 + length // 2])


def _metadata_yaml(version: int, topics: Sequence[Rosbag2Topic], counts: Mapping[str, int],
                   file_info: Sequence[tuple[str, int, int, int]],
                   written: Sequence[tuple[str, int, bytes]], custom: Mapping[str, str],
                   ros_distro: str) -> str:
    """metadata.yaml as rosbag2 of that ``version`` emits it (yaml-cpp block style)."""
    times = [t for _, t, _ in written]
    start = min(times) if times else 0
    duration = (max(times) - start) if times else 0
    out = ['rosbag2_bagfile_information:', f'  version: {version}',
           '  storage_identifier: mcap', '  duration:', f'    nanoseconds: {duration}',
           '  starting_time:', f'    nanoseconds_since_epoch: {start}',
           f'  message_count: {len(written)}', '  topics_with_message_count:']
    for topic in topics:
        out += ['    - topic_metadata:', f'        name: {topic.name}',
                f'        type: {topic.msgtype}', '        serialization_format: cdr']
        if version < 9:
            out.append('        offered_qos_profiles: '
                       + _yaml_double_quoted(qos_text(topic.offered_qos, version)))
        elif topic.offered_qos:
            out.append('        offered_qos_profiles:')
            for qos in topic.offered_qos:
                body = _qos_lines(qos, version)
                out.append('          - ' + body[0])
                out.extend('            ' + line for line in body[1:])
        else:
            out.append('        offered_qos_profiles: []')
        if version >= 7:
            out.append(f'        type_description_hash: {_type_hash(topic.msgtype)}')
        out.append(f'      message_count: {counts[topic.name]}')
    out += ['  compression_format: ""', '  compression_mode: ""', '  relative_file_paths:']
    out += [f'    - {name}' for name, *_ in file_info]
    if version >= 5:
        out.append('  files:')
        for name, file_start, file_duration, count in file_info:
            out += [f'    - path: {name}', '      starting_time:',
                    f'        nanoseconds_since_epoch: {file_start}', '      duration:',
                    f'        nanoseconds: {file_duration}', f'      message_count: {count}']
    if version >= 6:
        if custom:
            out.append('  custom_data:')
            out += [f'    {k}: {_yaml_double_quoted(v)}' for k, v in custom.items()]
        else:
            out.append('  custom_data: ~')
    if version >= 8:
        out.append(f'  ros_distro: {ros_distro}')
    return '\n'.join(out) + '\n'


# --- ready-made recordings -------------------------------------------------------------
def record_all_bag(path: str | Path, data_topic: Rosbag2Topic,
                   data: Sequence[tuple[int, bytes]], *, version: int = 9,
                   messages_per_file: int | None = None, log_every: int = 5,
                   recorded_on_foxy: bool = False, **kwargs) -> Rosbag2Bag:
    """``ros2 bag record -a`` of a graph publishing ``data`` on ``data_topic``.

    Beside the data: a /parameter_events message per node at the start (two nodes), and a
    /rosout log line every ``log_every`` data messages, received at the same time as the
    data message it follows (the recorder takes them in one batch).

    Version 4 is Foxy's: the QoS carry Fast DDS's Foxy "infinite" everywhere. With
    ``recorded_on_foxy`` and a later ``version``, the files are a Foxy recording whose
    metadata.yaml a later rosbag2 rebuilt (``ros2 bag reindex``): the channels keep Foxy's
    version-4 QoS text, metadata.yaml has the profiles rosbag2 decoded (Foxy's infinite
    translated to RMW_DURATION_INFINITE), written in ``version``'s format.
    """
    topics = [Rosbag2Topic(ROSOUT_TOPIC, LOG_TYPE, (ROSOUT_QOS, ROSOUT_QOS)),
              Rosbag2Topic(PARAMETER_EVENTS_TOPIC, PARAMETER_EVENT_TYPE,
                           (PARAMETER_EVENTS_QOS, PARAMETER_EVENTS_QOS)),
              data_topic]
    if version == 4:
        topics = [Rosbag2Topic(t.name, t.msgtype, tuple(foxy_qos(q) for q in t.offered_qos),
                               t.definition) for t in topics]
    elif recorded_on_foxy:
        topics = [Rosbag2Topic(t.name, t.msgtype, t.offered_qos, t.definition,
                               channel_qos=tuple(foxy_qos(q) for q in t.offered_qos))
                  for t in topics]
        kwargs.setdefault('channel_qos_version', 4)
    first = data[0][0] if data else 0
    messages: list[tuple[str, int, bytes]] = [
        (PARAMETER_EVENTS_TOPIC, first, parameter_event_bytes(first, '/talker')),
        (PARAMETER_EVENTS_TOPIC, first, parameter_event_bytes(first, '/_ros2cli_recorder'))]
    for i, (t_ns, raw) in enumerate(data):
        messages.append((data_topic.name, t_ns, raw))
        if i % log_every == 0:
            messages.append((ROSOUT_TOPIC, t_ns, log_bytes(t_ns, f'published sample {i}')))
    return write_rosbag2_bag(path, topics, messages, version=version,
                             messages_per_file=messages_per_file, **kwargs)


# --- reading MCAP files record by record (what a kill left on disk) --------------------------
MCAP_MAGIC = b'\x89MCAP0\r\n'
MCAP_MESSAGE, MCAP_CHUNK = 0x05, 0x06


def mcap_records(data: bytes) -> Iterator[tuple[int, bytes]]:
    """(opcode, body) of every whole top-level record after the magic (MCAP spec layout:
    opcode u8, length u64, body); a record cut by the end of ``data`` ends the walk.
    """
    assert data[:8] == MCAP_MAGIC, data[:8]
    pos = 8
    while pos + 9 <= len(data):
        opcode, length = data[pos], int.from_bytes(data[pos + 1:pos + 9], 'little')
        if pos + 9 + length > len(data):
            return
        yield opcode, data[pos + 9:pos + 9 + length]
        pos += 9 + length


def messages_in_whole_chunks(data: bytes) -> int:
    """Message records inside the whole chunks (uncompressed or zstd) of an MCAP file's bytes."""
    count = 0
    for opcode, body in mcap_records(data):
        if opcode != MCAP_CHUNK:
            continue
        # start, end, uncompressed size u64, crc u32, the compression name (u32 + text),
        # then the records' size u64 and the records
        name_length = int.from_bytes(body[28:32], 'little')
        name = body[32:32 + name_length].decode()
        at = 32 + name_length
        size = struct.unpack_from('<Q', body, at)[0]
        records = body[at + 8:at + 8 + size]
        if name == 'zstd':      # zstandard: not the decoder rosbags uses
            import zstandard
            records = zstandard.ZstdDecompressor().decompress(
                records, max_output_size=struct.unpack_from('<Q', body, 16)[0])
        else:
            assert name == '', f'chunk compression {name!r} is not counted here'
        count += sum(1 for op, _ in mcap_records(MCAP_MAGIC + records) if op == MCAP_MESSAGE)
    return count


def decoded_messages(bag: str | Path) -> dict[str, list]:
    """Every message of a bag, decoded (rosbags' Jazzy types), per topic in the bag's order."""
    from afv_data.bags.reader import read_messages
    store = jazzy_typestore()
    found: dict[str, list] = {}
    for topic, msgtype, _, raw in read_messages(bag):
        found.setdefault(topic, []).append(store.deserialize_cdr(raw, msgtype))
    return found
