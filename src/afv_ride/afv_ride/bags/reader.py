"""Read rosbag2 bags into Python values and numpy arrays (rosbags ``AnyReader``, no rclpy).

``read_messages`` yields the raw CDR bytes (what replay publishes straight
through); ``read_series``/``read_imu_series`` turn one field into arrays;
``bag_info`` summarises topics, types, counts and custom metadata.

A bag whose writer was killed (no ``metadata.yaml`` or no MCAP footer) raises
:class:`BagTruncatedError`; :func:`afv_ride.bags.recover.recover_bag` repairs it.
"""
from __future__ import annotations

import contextlib
import re
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from rosbags.highlevel import AnyReader, AnyReaderError
from ruamel.yaml import YAML, YAMLError

from afv_ride.bags.errors import BagError, BagNotFoundError, BagTopicError, BagTruncatedError
from afv_ride.bags.writer import jazzy_typestore

IMU_TYPE = 'sensor_msgs/msg/Imu'


@dataclass(frozen=True)
class TopicSummary:
    msgtype: str
    message_count: int


@dataclass(frozen=True)
class BagInfo:
    path: Path
    topics: dict[str, TopicSummary]
    message_count: int
    start_ns: int | None
    end_ns: int | None
    custom_data: dict[str, str] = field(default_factory=dict)

    @property
    def duration_s(self) -> float:
        if self.start_ns is None or self.end_ns is None:
            return 0.0
        return (self.end_ns - self.start_ns) * 1e-9


def _looks_truncated(path: Path) -> bool:
    if path.is_dir():
        if not (path / 'metadata.yaml').exists():
            return True
        files = list(path.glob('*.mcap'))
    else:
        files = [path]
    for mcap in files:
        with mcap.open('rb') as f:
            f.seek(0, 2)
            if f.tell() < 8 + 37:
                return True
            f.seek(-8, 2)
            if f.read(8) != b'\x89MCAP0\r\n':
                return True
    return False


@contextlib.contextmanager
def open_bag(bag: str | Path) -> Iterator[AnyReader]:
    """An open ``AnyReader`` on ``bag``, with errors turned into :class:`BagError` subclasses."""
    path = Path(bag)
    if not path.exists():
        raise BagNotFoundError(f'bag {path} does not exist')
    if _looks_truncated(path):
        raise BagTruncatedError(
            f'bag {path} is incomplete (no metadata.yaml or no MCAP footer: was the writer '
            f'killed?); repair it with afv_ride.bags.recover_bag({str(path)!r})')
    reader = AnyReader([path], default_typestore=jazzy_typestore())
    try:
        reader.open()
    except (AnyReaderError, OSError, KeyError, ValueError) as exc:
        raise BagTruncatedError(f'bag {path} cannot be read: {exc}') from None
    try:
        yield reader
    finally:
        reader.close()


def _select(reader: AnyReader, path: Path, topics: Iterable[str] | None) -> list:
    if topics is None:
        return list(reader.connections)
    wanted = list(topics)
    available = sorted({c.topic for c in reader.connections})
    missing = [t for t in wanted if t not in available]
    if missing:
        raise BagTopicError(f'bag {path}: topic(s) {", ".join(missing)} not in the bag '
                            f'(topics: {", ".join(available) or "none"})')
    return [c for c in reader.connections if c.topic in wanted]


def read_messages(bag: str | Path, topics: Iterable[str] | None = None,
                  ) -> Iterator[tuple[str, str, int, bytes]]:
    """Yield ``(topic, msgtype, t_ns, raw CDR bytes)`` in bag-time order.

    ``t_ns`` is the time the message was recorded (receive time), not its header stamp.
    """
    path = Path(bag)
    with open_bag(path) as reader:
        connections = _select(reader, path, topics)
        try:
            for conn, t_ns, raw in reader.messages(connections=connections):
                yield conn.topic, conn.msgtype, int(t_ns), bytes(raw)
        except (AnyReaderError, EOFError, OSError) as exc:
            raise BagTruncatedError(f'bag {path}: reading failed: {exc}') from None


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


def read_series(bag: str | Path, topic: str, field: str, *, msgtype: str | None = None,
                stamp: str = 'header', stamps_ns: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """``(t_s, values)`` of ``field`` (dotted, e.g. ``linear_acceleration.z`` or ``position[2]``).

    ``stamp='header'`` takes times from ``header.stamp``, ``'receive'`` from the bag's
    record time. ``msgtype``, if given, is checked against the topic's type. With
    ``stamps_ns`` the times are exact integer nanoseconds (int64) instead of float seconds.
    """
    if stamp not in ('header', 'receive'):
        raise BagError(f"stamp must be 'header' or 'receive', got {stamp!r}")
    path = Path(bag)
    getter = _field_getter(field)
    times: list[float | int] = []
    values: list[float] = []
    with open_bag(path) as reader:
        connections = _select(reader, path, [topic])
        types = {c.msgtype for c in connections}
        if msgtype is not None and types != {msgtype}:
            raise BagTopicError(f'bag {path}: topic {topic} carries {", ".join(sorted(types))}, '
                                f'expected {msgtype}')
        try:
            for conn, t_ns, raw in reader.messages(connections=connections):
                msg = reader.deserialize(raw, conn.msgtype)
                try:
                    value = getter(msg)
                except (AttributeError, IndexError):
                    raise BagTopicError(f'bag {path}: topic {topic} ({conn.msgtype}) has no '
                                        f'field {field!r}') from None
                if stamp == 'header':
                    header = getattr(msg, 'header', None)
                    if header is None:
                        raise BagTopicError(f'bag {path}: topic {topic} ({conn.msgtype}) has no '
                                            "header; use stamp='receive'")
                    sec, nanosec = header.stamp.sec, header.stamp.nanosec
                    times.append(sec * 1_000_000_000 + nanosec if stamps_ns
                                 else sec + nanosec * 1e-9)
                else:
                    times.append(t_ns if stamps_ns else t_ns * 1e-9)
                values.append(float(value))
        except (AnyReaderError, EOFError, OSError) as exc:
            raise BagTruncatedError(f'bag {path}: topic {topic}: reading failed: {exc}') from None
    return (np.asarray(times, dtype=np.int64 if stamps_ns else float),
            np.asarray(values, dtype=float))


def read_imu_series(bag: str | Path, topic: str) -> tuple[np.ndarray, np.ndarray]:
    """``(t_s from header stamps, linear_acceleration.z in m/s^2)`` of an Imu topic."""
    return read_series(bag, topic, 'linear_acceleration.z', msgtype=IMU_TYPE)


def read_custom_data(bag: str | Path) -> dict[str, str]:
    """The ``custom_data`` mapping of the bag's ``metadata.yaml`` (empty if none)."""
    path = Path(bag)
    meta = path / 'metadata.yaml'
    if not meta.exists():
        raise BagTruncatedError(f'bag {path} has no metadata.yaml (was the writer killed?); '
                                f'repair it with afv_ride.bags.recover_bag({str(path)!r})')
    try:
        document = YAML(typ='safe').load(meta.read_text('utf8'))
        custom = document['rosbag2_bagfile_information'].get('custom_data') or {}
    except (YAMLError, KeyError, TypeError, AttributeError) as exc:
        raise BagError(f'bag {path}: metadata.yaml is not rosbag2 metadata: {exc}') from None
    return {str(k): str(v) for k, v in custom.items()}


def bag_info(bag: str | Path) -> BagInfo:
    """Topics, message types, counts, time range and custom metadata of ``bag``."""
    path = Path(bag)
    with open_bag(path) as reader:
        topics: dict[str, TopicSummary] = {}
        for conn in reader.connections:
            old = topics.get(conn.topic)
            count = conn.msgcount + (old.message_count if old else 0)
            topics[conn.topic] = TopicSummary(conn.msgtype, count)
        custom = read_custom_data(path)
        count = sum(t.message_count for t in topics.values())
        start = reader.start_time if count else None
        end = reader.end_time - 1 if count else None
        return BagInfo(path, topics, count, start, end, custom)
