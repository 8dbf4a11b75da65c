"""Write rosbag2 (version 9, MCAP storage) bags from already-serialized CDR messages.

:class:`BagWriter` wraps :class:`rosbags.rosbag2.Writer`. It takes the bytes that
rclpy raw subscriptions deliver (or that ``Typestore.serialize_cdr`` makes) by
topic name and message type, e.g. ``'sensor_msgs/msg/Imu'``.

Kill safety: rosbags closes an MCAP chunk only every 1 MiB and writes the
summary and ``metadata.yaml`` at close. This wrapper closes chunks once they
hold ``chunk_size_bytes`` (default 64 KiB) and flushes them to the file, so a
process killed with SIGKILL loses at most the last open chunk; :meth:`flush`
closes the open chunk on demand (the recorder calls it on a timer). The custom
data is also kept in a side file (:data:`CUSTOM_DATA_SIDE_FILE`) while the bag is
open, so :func:`afv_ride.bags.recover.recover_bag` can restore it; the side file
is removed on a clean close, when the custom data is in ``metadata.yaml``.

This relies on two attributes of the rosbags 0.11 MCAP storage writer
(``chunk`` and ``close_chunk``); if they are missing, chunks fall back to the
rosbags default size and a warning is not possible here, so
:attr:`BagWriter.small_chunks` reports it.
"""
from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from types import TracebackType

from rosbags.interfaces import Connection, Qos
from rosbags.rosbag2 import StoragePlugin, Writer, WriterError
from rosbags.typesys import Stores, get_typestore
from rosbags.typesys.store import Typestore

from afv_ride.bags.errors import BagError, BagExistsError, BagTopicError

#: Name of the file (inside the bag directory) that holds the custom data while writing.
CUSTOM_DATA_SIDE_FILE = 'custom_data.partial.json'

DEFAULT_CHUNK_SIZE_BYTES = 64 * 1024

_TYPESTORE: Typestore | None = None


def jazzy_typestore() -> Typestore:
    """The rosbags type store of ROS 2 Jazzy (shared, created once)."""
    global _TYPESTORE
    if _TYPESTORE is None:
        _TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
    return _TYPESTORE


class BagWriter:
    """A rosbag2 MCAP bag being written; use as a context manager or call :meth:`close`.

    Args:
        path: bag directory to create; must not exist.
        custom_data: string key/value pairs stored in ``metadata.yaml`` ``custom_data``.
        chunk_size_bytes: an MCAP chunk is closed and flushed once it holds this many bytes.
        typestore: where message definitions come from (default: ROS 2 Jazzy).
    """

    def __init__(self, path: str | Path, *, custom_data: Mapping[str, str] | None = None,
                 chunk_size_bytes: int = DEFAULT_CHUNK_SIZE_BYTES,
                 typestore: Typestore | None = None) -> None:
        self.path = Path(path)
        if chunk_size_bytes < 1:
            raise BagError(f'bag {self.path}: chunk_size_bytes must be >= 1, got {chunk_size_bytes}')
        if self.path.exists():
            raise BagExistsError(f'bag {self.path} exists already; refusing to overwrite it '
                                 '(choose another output path or remove it)')
        self._chunk_size = int(chunk_size_bytes)
        self._typestore = typestore or jazzy_typestore()
        self._custom: dict[str, str] = {}
        self._connections: dict[str, Connection] = {}
        self._counts: dict[str, int] = {}
        self.path.parent.mkdir(parents=True, exist_ok=True)
        try:
            self._writer: Writer | None = Writer(self.path, version=9,
                                                 storage_plugin=StoragePlugin.MCAP)
            self._writer.open()
        except WriterError as exc:
            raise BagExistsError(f'bag {self.path}: {exc}') from None
        storage = self._writer.storage
        self.small_chunks = hasattr(storage, 'chunk') and hasattr(storage, 'close_chunk')
        for key, value in (custom_data or {}).items():
            self.set_custom_data(key, value)
        self._write_side_file()

    # --- metadata ---------------------------------------------------------
    def set_custom_data(self, key: str, value: str) -> None:
        """Store ``key: value`` (both strings) in the bag's custom data."""
        if not isinstance(key, str) or not isinstance(value, str):
            raise BagError(f'bag {self.path}: custom data must map str to str, '
                           f'got {key!r}: {type(value).__name__}')
        writer = self._open_writer()
        writer.set_custom_data(key, value)
        self._custom[key] = value
        self._write_side_file()

    @property
    def custom_data(self) -> dict[str, str]:
        return dict(self._custom)

    def _write_side_file(self) -> None:
        side = self.path / CUSTOM_DATA_SIDE_FILE
        tmp = side.with_suffix('.tmp')
        tmp.write_text(json.dumps(self._custom, indent=1, sort_keys=True), 'utf8')
        tmp.replace(side)

    # --- topics and messages ----------------------------------------------
    def add_topic(self, topic: str, msgtype: str, *,
                  offered_qos_profiles: Sequence[Qos] = ()) -> None:
        """Register ``topic`` with message type ``msgtype`` (idempotent for the same type)."""
        writer = self._open_writer()
        known = self._connections.get(topic)
        if known is not None:
            if known.msgtype != msgtype:
                raise BagTopicError(f'bag {self.path}: topic {topic} is recorded as '
                                    f'{known.msgtype}, cannot add it again as {msgtype}')
            return
        if msgtype not in self._typestore.fielddefs:
            raise BagTopicError(f'bag {self.path}: topic {topic}: message type {msgtype!r} is '
                                'not in the ROS 2 Jazzy type store (standard interfaces only)')
        self._connections[topic] = writer.add_connection(
            topic, msgtype, typestore=self._typestore,
            offered_qos_profiles=list(offered_qos_profiles))
        self._counts[topic] = 0

    def write(self, topic: str, timestamp_ns: int, data: bytes | bytearray | memoryview) -> None:
        """Write one serialized (CDR) message received at ``timestamp_ns`` on ``topic``."""
        writer = self._open_writer()
        conn = self._connections.get(topic)
        if conn is None:
            raise BagTopicError(f'bag {self.path}: topic {topic} was not added '
                                f'(known: {sorted(self._connections) or "none"})')
        if timestamp_ns < 0:
            raise BagError(f'bag {self.path}: topic {topic}: negative timestamp {timestamp_ns} ns')
        writer.write(conn, int(timestamp_ns), bytes(data))
        self._counts[topic] += 1
        if self.small_chunks and writer.storage.chunk.bio.tell() >= self._chunk_size:
            self._close_chunk()

    def flush(self) -> None:
        """Close the open chunk (if it holds messages) and flush it to the file."""
        if self._writer is not None and self.small_chunks and self._writer.storage.chunk.msgs:
            self._close_chunk()

    def _close_chunk(self) -> None:
        storage = self._writer.storage
        storage.close_chunk()
        storage.bio.flush()

    @property
    def counts(self) -> dict[str, int]:
        """Messages written so far, per topic."""
        return dict(self._counts)

    @property
    def topics(self) -> dict[str, str]:
        """Registered topics and their message types."""
        return {t: c.msgtype for t, c in self._connections.items()}

    # --- life cycle -------------------------------------------------------
    @property
    def closed(self) -> bool:
        return self._writer is None

    def _open_writer(self) -> Writer:
        if self._writer is None:
            raise BagError(f'bag {self.path} is closed')
        return self._writer

    def close(self) -> None:
        """Write the MCAP summary and ``metadata.yaml`` (idempotent)."""
        writer, self._writer = self._writer, None
        if writer is None:
            return
        writer.close()
        (self.path / CUSTOM_DATA_SIDE_FILE).unlink(missing_ok=True)

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()
