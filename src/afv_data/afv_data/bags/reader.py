"""Read rosbag2 bags into Python values and numpy arrays (rosbags, no rclpy).

``read_messages`` yields the raw CDR bytes (what replay publishes straight
through); ``read_series``/``read_imu_series`` turn one field into arrays;
``iter_series_blocks`` yields the same values in blocks of a bounded size, message by
message and chunk by chunk (memory independent of the bag's length: the end-of-run
figures of a long ride); ``bag_info`` summarises topics, types, counts and custom metadata.
Chunks may be compressed (zstd, lz4: rosbags decompresses them one at a time).

Bags that ``ros2 bag record`` wrote are read the way rosbag2 reads them: every
storage file the bag lists (a bag split with ``--max-bag-size`` has several), each
through its own MCAP summary, topics matched by *name*. (rosbags' directory reader
also matches the QoS text of ``metadata.yaml`` against each file's channels, and
silently skips the files whose text differs.) Messages come in the bag's order:
by receive (log) time, messages of equal time in file and record order, however
many share one time. The times of the bag are those of its messages, not the
``starting_time`` that ``metadata.yaml`` claims.

Nothing is dropped without a word: the counts of ``metadata.yaml`` must agree
with the files' own statistics (else :class:`BagError`), and a read that ends
with fewer (or more) messages on a topic than the bag holds raises
:class:`BagTruncatedError` naming the topic and both counts.

A bag whose writer was killed (no ``metadata.yaml`` or no MCAP footer) raises
:class:`BagTruncatedError` naming the command that repairs it
(``afv-ride daq recover BAG``, which also re-indexes a split bag).
"""
from __future__ import annotations

import contextlib
import heapq
import re
import shlex
import sys
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.rosbag2 import ReaderError
from rosbags.typesys.store import Typestore
from ruamel.yaml import YAML, YAMLError

from afv_data.bags.cdr_fields import field_layout, gather
from afv_data.bags.errors import BagError, BagNotFoundError, BagTopicError, BagTruncatedError
from afv_data.bags.writer import jazzy_typestore

if sys.version_info >= (3, 14):     # rosbags decompresses zstd chunks with it
    from compression.zstd import ZstdError
else:
    from backports.zstd import ZstdError

IMU_TYPE = 'sensor_msgs/msg/Imu'
MCAP_MAGIC = b'\x89MCAP0\r\n'
_FOOTER_BYTES = 37
STORAGE_SUFFIXES = ('.mcap', '.db3')


@dataclass(frozen=True)
class TopicSummary:
    msgtype: str
    message_count: int
    #: QoS profiles (rosbags ``Qos``) the recorded publishers offered, from the files
    offered_qos: tuple = ()


@dataclass(frozen=True)
class BagInfo:
    path: Path
    topics: dict[str, TopicSummary]
    message_count: int
    start_ns: int | None            # receive time of the first message
    end_ns: int | None              # receive time of the last message
    custom_data: dict[str, str] = field(default_factory=dict)
    files: tuple[Path, ...] = ()
    metadata_version: int | None = None     # None: no metadata.yaml (a single .mcap file)

    @property
    def duration_s(self) -> float:
        if self.start_ns is None or self.end_ns is None:
            return 0.0
        return (self.end_ns - self.start_ns) * 1e-9


def recover_command(path: str | Path) -> str:
    """The command that repairs ``path``, quoted for a shell."""
    return f'afv-ride daq recover {shlex.quote(str(path))}'


def _natural_key(path: Path) -> list:
    return [int(part) if part.isdigit() else part for part in re.split(r'(\d+)', path.name)]


def storage_files(directory: str | Path) -> list[Path]:
    """The ``.mcap`` (and ``.db3``) files of a bag directory in rosbag2's order.

    rosbag2 names the files of a split bag ``<name>_<i>.mcap``; they are sorted by the
    numbers in their names (``_10`` after ``_9``), not as text.
    """
    directory = Path(directory)
    return sorted((p for p in directory.iterdir()
                   if p.is_file() and p.suffix in STORAGE_SUFFIXES), key=_natural_key)


def _mcap_intact(file: Path) -> bool:
    with file.open('rb') as f:
        if f.read(8) != MCAP_MAGIC:
            return False
        f.seek(0, 2)
        if f.tell() < 8 + _FOOTER_BYTES:
            return False
        f.seek(-8, 2)
        return f.read(8) == MCAP_MAGIC


def read_metadata(bag: str | Path) -> dict:
    """``rosbag2_bagfile_information`` of ``bag``'s ``metadata.yaml`` (any version 1-9)."""
    path = Path(bag)
    meta = path / 'metadata.yaml'
    if not meta.exists():
        raise BagTruncatedError(f'bag {path} has no metadata.yaml (was the writer killed?); '
                                f'repair it with: {recover_command(path)}')
    try:
        document = YAML(typ='safe').load(meta.read_text('utf8'))
        info = document['rosbag2_bagfile_information']
        if not isinstance(info, dict):
            raise TypeError('rosbag2_bagfile_information is not a mapping')
        int(info['version'])
    except (YAMLError, KeyError, TypeError, ValueError, AttributeError, UnicodeDecodeError,
            OSError) as exc:
        raise BagError(f'bag {path}: metadata.yaml is not rosbag2 metadata: {exc}') from None
    return info


@dataclass(frozen=True)
class _Layout:
    path: Path
    files: tuple[Path, ...]
    metadata: dict | None


def _layout(bag: str | Path) -> _Layout:
    """Which files make up ``bag``; refuses missing, damaged and inconsistent bags."""
    path = Path(bag)
    if not path.exists():
        raise BagNotFoundError(f'bag {path} does not exist')
    if path.is_file():
        return _file_layout(path)
    on_disk = storage_files(path)
    if not (path / 'metadata.yaml').exists():
        if not on_disk:
            raise BagError(f'{path} is not a bag (no metadata.yaml and no .mcap file in it)')
        raise BagTruncatedError(
            f'bag {path} is incomplete (no metadata.yaml: was the writer killed?); repair it '
            f'with: {recover_command(path)}')
    metadata = read_metadata(path)
    listed = _listed_files(path, metadata)
    compressed = str(metadata.get('compression_mode') or '').lower() not in ('', 'none')
    _check_listed(path, listed, on_disk, compressed)
    files = tuple(path / name for name in listed)
    if not compressed:
        _check_footers(path, files)
    return _Layout(path, files, metadata)


def _file_layout(path: Path) -> _Layout:
    """A bag given as one ``.mcap`` file."""
    if path.suffix != '.mcap':
        raise BagError(f'{path} is not a bag (expected a rosbag2 directory with a '
                       'metadata.yaml, or an .mcap file)')
    if not _mcap_intact(path):
        raise BagTruncatedError(f'{path} is not a complete MCAP file (no footer: was the '
                                'writer killed?)')
    return _Layout(path, (path,), None)


def _listed_files(path: Path, metadata: dict) -> list[str]:
    """The storage file names ``metadata.yaml`` lists (at least one)."""
    try:
        listed = [Path(str(p)).name for p in metadata.get('relative_file_paths') or []]
    except TypeError:
        raise BagError(f'bag {path}: metadata.yaml relative_file_paths is not a list') from None
    if not listed:
        raise BagError(f'bag {path}: metadata.yaml lists no storage files')
    return listed


def _check_listed(path: Path, listed: list[str], on_disk: list[Path], compressed: bool) -> None:
    """Every listed file is there and, unless the bag is file-compressed, every file is listed."""
    missing = [name for name in listed if not (path / name).exists()]
    if missing:
        raise BagTruncatedError(f'bag {path}: metadata.yaml lists {", ".join(missing)}, which '
                                'is not in the bag directory')
    unlisted = [p.name for p in on_disk if p.name not in listed]
    if unlisted and not compressed:
        raise BagError(f'bag {path}: {", ".join(unlisted)} is not listed in metadata.yaml, so '
                       'its messages would be left out; re-index the bag (metadata.yaml is '
                       f'rebuilt from all its files) with: {recover_command(path)}')


def _check_footers(path: Path, files: tuple[Path, ...]) -> None:
    """Every MCAP file of the bag ends with its footer (its writer was not killed)."""
    for file in files:
        if file.suffix == '.mcap' and not _mcap_intact(file):
            raise BagTruncatedError(
                f'bag {path} is incomplete ({file.name} has no MCAP footer: was the writer '
                f'killed?); repair it with: {recover_command(path)}')


def _metadata_counts(layout: _Layout) -> dict[str, tuple[str, int]]:
    counts: dict[str, tuple[str, int]] = {}
    for entry in (layout.metadata or {}).get('topics_with_message_count') or []:
        try:
            topic = entry['topic_metadata']
            counts[str(topic['name'])] = (str(topic['type']), int(entry['message_count']))
        except (KeyError, TypeError, ValueError):
            raise BagError(f'bag {layout.path}: metadata.yaml has a malformed entry in '
                           f'topics_with_message_count: {entry!r}') from None
    return counts


class BagReader:
    """An open bag: its files, topics, expected counts, and ordered, counted messages.

    Use through :func:`open_bag`. ``connections`` are rosbags connections, one per topic
    and file; :meth:`messages` yields ``(connection, t_ns, raw)`` in the bag's order and
    raises at the end if a topic came out short.
    """

    def __init__(self, layout: _Layout, reader: AnyReader) -> None:
        self.path = layout.path
        self.files = layout.files
        self.metadata = layout.metadata
        self._reader = reader
        self.connections = list(reader.connections)
        self.topics = self._summarise(layout)

    # --- what the bag holds ------------------------------------------------------------
    def _summarise(self, layout: _Layout) -> dict[str, TopicSummary]:
        types: dict[str, str] = {}
        counts: dict[str, int] = {}
        qos: dict[str, tuple] = {}
        for conn in self.connections:
            known = types.setdefault(conn.topic, conn.msgtype)
            if known != conn.msgtype:
                raise BagTopicError(f'bag {self.path}: topic {conn.topic} is recorded as both '
                                    f'{known} and {conn.msgtype}')
            counts[conn.topic] = counts.get(conn.topic, 0) + conn.msgcount
            profiles = tuple(getattr(conn.ext, 'offered_qos_profiles', ()) or ())
            if profiles and not qos.get(conn.topic):
                qos[conn.topic] = profiles
        declared = _metadata_counts(layout)
        if layout.metadata is not None and not self._compressed:
            problems = []
            for topic, (msgtype, count) in declared.items():
                if topic in types and types[topic] != msgtype:
                    problems.append(f'{topic} is {msgtype} in metadata.yaml but {types[topic]} '
                                    'in the files')
                elif counts.get(topic, 0) != count:
                    problems.append(f'{topic}: metadata.yaml says {count} messages, the files '
                                    f'hold {counts.get(topic, 0)}')
            problems += [f'{topic}: {counts[topic]} messages in the files, not in metadata.yaml'
                         for topic in counts if topic not in declared and counts[topic]]
            if problems:
                raise BagError(f'bag {self.path} is inconsistent: {"; ".join(problems)}')
        elif self._compressed:
            # rosbags' directory reader: its counts are metadata.yaml's
            counts = {t: c for t, (_, c) in declared.items()} or counts
        return {t: TopicSummary(types.get(t, declared.get(t, ('', 0))[0]), counts.get(t, 0),
                                qos.get(t, ())) for t in sorted(set(types) | set(declared))}

    @property
    def _compressed(self) -> bool:
        return str((self.metadata or {}).get('compression_mode') or '').lower() not in ('',
                                                                                     'none')

    @property
    def message_count(self) -> int:
        return sum(t.message_count for t in self.topics.values())

    @property
    def start_ns(self) -> int | None:
        return self._reader.start_time if self.message_count else None

    @property
    def end_ns(self) -> int | None:
        return self._reader.end_time - 1 if self.message_count else None

    @property
    def custom_data(self) -> dict[str, str]:
        if self.metadata is None:
            return {}
        custom = self.metadata.get('custom_data') or {}
        if not isinstance(custom, dict):
            raise BagError(f'bag {self.path}: metadata.yaml custom_data is not a mapping')
        return {str(k): str(v) for k, v in custom.items()}

    def info(self) -> BagInfo:
        version = None if self.metadata is None else int(self.metadata['version'])
        return BagInfo(self.path, dict(self.topics), self.message_count, self.start_ns,
                       self.end_ns, self.custom_data, self.files, version)

    # --- messages ------------------------------------------------------------------------
    def select(self, topics: Iterable[str] | None) -> list:
        """The connections of ``topics`` (all if None); a topic not in the bag is refused."""
        if topics is None:
            return list(self.connections)
        wanted = list(topics)
        available = sorted(self.topics)
        missing = [t for t in wanted if t not in available]
        if missing:
            raise BagTopicError(f'bag {self.path}: topic(s) {", ".join(missing)} not in the bag '
                                f'(topics: {", ".join(available) or "none"})')
        return [c for c in self.connections if c.topic in wanted]

    def messages(self, connections: list) -> Iterator[tuple[object, int, bytes]]:
        """``(connection, t_ns, raw)`` by receive time, ties in file and record order.

        At the end, the messages of each selected topic are counted against the bag's
        count for it: a shortfall raises :class:`BagTruncatedError`.
        """
        topics = {c.topic for c in connections}
        expected = {t: self.topics[t].message_count for t in topics}
        got = dict.fromkeys(topics, 0)
        try:
            for conn, t_ns, raw in self._ordered(connections):
                got[conn.topic] += 1
                yield conn, t_ns, raw
        except (AnyReaderError, ReaderError, EOFError, OSError, KeyError, ValueError,
                IndexError, ZstdError, RuntimeError) as exc:
            # ZstdError: a damaged zstd chunk; RuntimeError: lz4's, likewise
            raise BagTruncatedError(f'bag {self.path}: reading failed after '
                                    f'{sum(got.values())} messages: {exc}') from None
        lost = [f'{t}: {got[t]} of {expected[t]}' for t in sorted(topics) if got[t] != expected[t]]
        if lost:
            raise BagTruncatedError(f'bag {self.path}: read {sum(got.values())} of '
                                    f'{sum(expected.values())} messages ({"; ".join(lost)}); '
                                    'the bag is damaged or its files do not match its index')

    def _ordered(self, connections: list) -> Iterator[tuple[object, int, bytes]]:
        if self._compressed:        # one rosbags directory reader: it orders the files
            yield from self._reader.messages(connections=connections)
            return
        # one stream per file, in the bag's file order; heapq.merge is stable, so messages
        # of equal time keep the file order (and each file its own record order)
        streams = []
        for index, sub in enumerate(self._reader.readers):     # rosbags' rosbag2 Readers
            own = {id(c) for c in sub.connections}
            mine = [c for c in connections if id(c) in own]
            if mine:
                streams.append(_tagged(index, sub.messages(connections=mine)))
        for _, conn, t_ns, raw in heapq.merge(*streams, key=lambda item: item[2]):
            yield conn, int(t_ns), bytes(raw)

    def deserialize(self, raw: bytes, msgtype: str) -> object:
        return self._reader.deserialize(raw, msgtype)

    @property
    def typestore(self) -> Typestore:
        """The type store rosbags built from the bag's own message definitions."""
        return self._reader.typestore


def _tagged(index: int, stream) -> Iterator[tuple[int, object, int, bytes]]:
    for conn, t_ns, raw in stream:
        yield index, conn, t_ns, raw


@contextlib.contextmanager
def open_bag(bag: str | Path) -> Iterator[BagReader]:
    """An open :class:`BagReader` on ``bag``, errors turned into :class:`BagError` subclasses."""
    layout = _layout(bag)
    compressed = layout.metadata is not None and str(
        layout.metadata.get('compression_mode') or '').lower() not in ('', 'none')
    paths = [layout.path] if compressed else list(layout.files)
    try:
        reader = AnyReader(paths, default_typestore=jazzy_typestore())
        reader.open()
    except (AnyReaderError, ReaderError, OSError, KeyError, ValueError, TypeError) as exc:
        raise BagTruncatedError(f'bag {layout.path} cannot be read: {exc}') from None
    try:
        yield BagReader(layout, reader)
    finally:
        reader.close()


def read_messages(bag: str | Path, topics: Iterable[str] | None = None,
                  ) -> Iterator[tuple[str, str, int, bytes]]:
    """Yield ``(topic, msgtype, t_ns, raw CDR bytes)`` in the bag's order.

    ``t_ns`` is the time the message was recorded (receive time), not its header stamp.
    Every message of the selected topics comes out, or the iteration ends in
    :class:`BagTruncatedError` saying how many of how many were read.
    """
    path = Path(bag)
    with open_bag(path) as reader:
        for conn, t_ns, raw in reader.messages(reader.select(topics)):
            yield conn.topic, conn.msgtype, t_ns, raw


_PART = re.compile(r'^([A-Za-z_][A-Za-z0-9_]*)(?:\[(\d+)\])?$')


def _field_getter(field_path: str):
    parts = []
    for part in field_path.split('.'):
        match = _PART.match(part)
        if not match:
            raise BagError(f'field {field_path!r}: part {part!r} is not a name or name[index]')
        parts.append((match.group(1), None if match.group(2) is None else int(match.group(2))))

    def get(msg):
        value = msg
        for name, index in parts:
            value = getattr(value, name)
            if index is not None:
                value = value[index]
        return value
    return get


#: Messages per block of :func:`iter_series_blocks` (a block's arrays are 16 B per message).
SERIES_BLOCK_MESSAGES = 8192
@dataclass(frozen=True)
class SeriesBlock:
    """Consecutive values of one topic's field: ``stamps_ns`` (int64) and ``values`` (float)."""

    topic: str
    stamps_ns: np.ndarray
    values: np.ndarray


class _SeriesDecoder:
    """Turns a topic's raw messages into (stamps, values), a block at a time.

    A numeric field at a place the message definition fixes (and the header stamp) is read
    straight from the CDR bytes of the whole block with numpy
    (:mod:`afv_data.bags.cdr_fields`: the place derived from the bag's own definition, the
    one rosbags deserialises with); anything else, or a block with a big-endian or
    malformed message, is deserialised message by message.
    """

    def __init__(self, reader: BagReader, topic: str, msgtype: str, field: str,
                 stamp: str) -> None:
        self.reader, self.topic, self.msgtype, self.field, self.stamp = (
            reader, topic, msgtype, field, stamp)
        self.getter = _field_getter(field)
        store = reader.typestore
        layouts = [field_layout(store, msgtype, field)]
        if stamp == 'header':
            layouts += [field_layout(store, msgtype, 'header.stamp.sec'),
                        field_layout(store, msgtype, 'header.stamp.nanosec')]
        self.layouts = layouts if all(layouts) else None
        self.decoded = 0

    def decode(self, raws: list[bytes], receive_ns: list[int]) -> SeriesBlock:
        if self.layouts is not None:
            block = self._gathered(raws, receive_ns)
            if block is not None:
                self.decoded += len(raws)
                return block
        stamps = np.empty(len(raws), dtype=np.int64)
        values = np.empty(len(raws), dtype=float)
        for i, (raw, t_ns) in enumerate(zip(raws, receive_ns, strict=True)):
            stamps[i], values[i] = self._one(raw, t_ns)
            self.decoded += 1
        return SeriesBlock(self.topic, stamps, values)

    def _gathered(self, raws: list[bytes], receive_ns: list[int]) -> SeriesBlock | None:
        columns = gather(raws, self.layouts)
        if columns is None:
            return None         # big-endian or malformed: the general path
        if self.stamp == 'header':
            sec, nanosec = (c.astype(np.int64) for c in columns[1:])
            stamps = sec * 1_000_000_000 + nanosec
        else:
            stamps = np.asarray(receive_ns, dtype=np.int64)
        return SeriesBlock(self.topic, stamps, columns[0].astype(float))

    def _one(self, raw: bytes, t_ns: int) -> tuple[int, float]:
        path, topic = self.reader.path, self.topic
        try:
            msg = self.reader.deserialize(raw, self.msgtype)
        except AnyReaderError as exc:
            raise BagTruncatedError(f'bag {path}: topic {topic}: message {self.decoded} '
                                    f'cannot be decoded: {exc}') from None
        try:
            value = self.getter(msg)
        except (AttributeError, IndexError):
            raise BagTopicError(f'bag {path}: topic {topic} ({self.msgtype}) has no '
                                f'field {self.field!r}') from None
        if self.stamp == 'receive':
            return int(t_ns), float(value)
        header = getattr(msg, 'header', None)
        if header is None:
            raise BagTopicError(f'bag {path}: topic {topic} ({self.msgtype}) has no '
                                "header; use stamp='receive'")
        return header.stamp.sec * 1_000_000_000 + header.stamp.nanosec, float(value)


def iter_series_blocks(bag: str | Path, topics: Iterable[str], field: str, *,
                       msgtype: str | None = None, stamp: str = 'header',
                       block_messages: int = SERIES_BLOCK_MESSAGES) -> Iterator[SeriesBlock]:
    """``field`` of each of ``topics``, in blocks of at most ``block_messages`` messages.

    One pass over the bag, message by message (rosbags reads one chunk at a time), so the
    memory used does not depend on the bag's length. Each topic's blocks come in the bag's
    order (receive time) and hold every one of its messages, or the iteration ends in
    :class:`BagTruncatedError`; blocks of different topics interleave. ``stamp`` and
    ``msgtype`` as for :func:`read_series`; the stamps are integer nanoseconds.
    """
    if stamp not in ('header', 'receive'):
        raise BagError(f"stamp must be 'header' or 'receive', got {stamp!r}")
    if block_messages < 1:
        raise BagError(f'block_messages must be >= 1, got {block_messages}')
    path = Path(bag)
    wanted = list(dict.fromkeys(topics))
    _field_getter(field)        # a malformed field is refused before reading
    with open_bag(path) as reader:
        connections = reader.select(wanted)
        decoders: dict[str, _SeriesDecoder] = {}
        for topic in wanted:
            types = {c.msgtype for c in connections if c.topic == topic}
            if msgtype is not None and types != {msgtype}:
                raise BagTopicError(f'bag {path}: topic {topic} carries '
                                    f'{", ".join(sorted(types))}, expected {msgtype}')
            decoders[topic] = _SeriesDecoder(reader, topic, next(iter(types)), field, stamp)
        raws: dict[str, list[bytes]] = {t: [] for t in wanted}
        receive: dict[str, list[int]] = {t: [] for t in wanted}
        for conn, t_ns, raw in reader.messages(connections):
            pending = raws[conn.topic]
            pending.append(raw)
            receive[conn.topic].append(t_ns)
            if len(pending) >= block_messages:
                yield decoders[conn.topic].decode(pending, receive[conn.topic])
                raws[conn.topic], receive[conn.topic] = [], []
        for topic in wanted:
            if raws[topic]:
                yield decoders[topic].decode(raws[topic], receive[topic])


def read_series(bag: str | Path, topic: str, field: str, *, msgtype: str | None = None,
                stamp: str = 'header', stamps_ns: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """``(t_s, values)`` of ``field`` (dotted, e.g. ``linear_acceleration.z`` or ``position[2]``).

    ``stamp='header'`` takes times from ``header.stamp``, ``'receive'`` from the bag's
    record time. ``msgtype``, if given, is checked against the topic's type. With
    ``stamps_ns`` the times are exact integer nanoseconds (int64) instead of float seconds.
    The values are in the bag's order (receive time); every message of the topic is in
    them, or :class:`BagTruncatedError` is raised.
    """
    blocks = list(iter_series_blocks(bag, [topic], field, msgtype=msgtype, stamp=stamp))
    stamps = (np.concatenate([b.stamps_ns for b in blocks]) if blocks
              else np.zeros(0, dtype=np.int64))
    values = np.concatenate([b.values for b in blocks]) if blocks else np.zeros(0)
    if stamps_ns:
        return stamps, values
    if stamp == 'header':       # sec + nanosec * 1e-9, as the message holds them
        second = 1_000_000_000
        return (stamps // second).astype(float) + (stamps % second) * 1e-9, values
    return stamps * 1e-9, values


def read_imu_series(bag: str | Path, topic: str) -> tuple[np.ndarray, np.ndarray]:
    """``(t_s from header stamps, linear_acceleration.z in m/s^2)`` of an Imu topic."""
    return read_series(bag, topic, 'linear_acceleration.z', msgtype=IMU_TYPE)


def read_custom_data(bag: str | Path) -> dict[str, str]:
    """The ``custom_data`` mapping of the bag's ``metadata.yaml`` (empty if none)."""
    path = Path(bag)
    if path.is_file() and path.suffix == '.mcap':
        return {}
    custom = read_metadata(path).get('custom_data') or {}
    if not isinstance(custom, dict):
        raise BagError(f'bag {path}: metadata.yaml custom_data is not a mapping')
    return {str(k): str(v) for k, v in custom.items()}


def bag_info(bag: str | Path) -> BagInfo:
    """Topics, message types, counts, time range and custom metadata of ``bag``."""
    with open_bag(bag) as reader:
        return reader.info()
