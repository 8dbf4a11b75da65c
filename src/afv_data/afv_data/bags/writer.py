"""Write rosbag2 (version 9, MCAP storage) bags from already-serialized CDR messages.

:class:`BagWriter` wraps :class:`rosbags.rosbag2.Writer`. It takes the bytes that
rclpy raw subscriptions deliver (or that ``Typestore.serialize_cdr`` makes) by
topic name and message type, e.g. ``'sensor_msgs/msg/Imu'``.

Chunks are compressed with zstd by default (``compression='zstd'``; ``'none'`` writes
them as they are): the MCAP storage's own chunk compression, as rosbag2's MCAP presets
``zstd_fast``/``zstd_small`` do it, so ``metadata.yaml`` says ``compression_mode: ''`` and
``compression_format: ''`` (those name rosbag2's file/message compression, not used here)
and every MCAP reader (rosbags, the mcap library, Foxglove) reads the file. rosbags
compresses at zstd's default level 3; a chunk is closed at ``chunk_size_bytes`` of
*uncompressed* records, so what a kill can lose stays the same with or without it.

Kill safety: rosbags buffers its MCAP file, keeps the schema and channel records
in the open chunk, closes a chunk only every 1 MiB and writes the summary and
``metadata.yaml`` at close, so a writer killed early leaves an empty file. This
wrapper puts every record on disk as soon as it can:

* the MCAP header when the bag is created;
* each topic's schema and channel records when the topic is added (in the data
  section, outside chunks, as the MCAP specification allows; messages already
  in the open chunk go first);
* each chunk once it holds ``chunk_size_bytes`` (default 64 KiB), and the open
  chunk whenever :meth:`flush` is called (the recorder calls it on a timer).

A process killed with SIGKILL at any moment thus leaves an MCAP file that
:func:`afv_data.bags.recover.recover_bag` (``afv-ride daq recover BAG``) repairs,
losing at most the open chunk. The custom data is also kept in a side file
(:data:`CUSTOM_DATA_SIDE_FILE`) while the bag is open, so recovery can restore
it; the side file is removed on a clean close, when the custom data is in
``metadata.yaml``.

This relies on three attributes of the rosbags 0.11 MCAP storage writer (the
file ``bio``, the open ``chunk`` and ``close_chunk``); if one is missing, records
reach the disk only when rosbags writes them and :attr:`BagWriter.small_chunks`
is false.
"""
from __future__ import annotations

import json
import sys
from collections.abc import Mapping, Sequence
from io import BytesIO
from pathlib import Path
from types import TracebackType

import numpy as np
from rosbags.interfaces import Connection, Qos
from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer, WriterError
from rosbags.typesys import Stores, get_typestore
from rosbags.typesys.store import Typestore

from afv_data.bag_options import CHUNK_COMPRESSIONS, DEFAULT_CHUNK_COMPRESSION
from afv_data.bags.errors import BagError, BagExistsError, BagTopicError

#: Name of the file (inside the bag directory) that holds the custom data while writing.
CUSTOM_DATA_SIDE_FILE = 'custom_data.partial.json'

DEFAULT_CHUNK_SIZE_BYTES = 64 * 1024

if sys.version_info >= (3, 14):     # the zstd rosbags itself uses
    from compression import zstd
else:
    from backports import zstd

_TYPESTORE: Typestore | None = None
#: zstd frames with a content checksum (xxhash64, 4 bytes a chunk): rosbags writes no chunk
#: CRC, so without it a damaged compressed chunk could decompress into altered messages
_ZSTD_OPTIONS = {zstd.CompressionParameter.checksum_flag: 1}


def _zstd_with_checksum(data: bytes) -> bytes:
    return zstd.compress(data, options=_ZSTD_OPTIONS)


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
        chunk_size_bytes: an MCAP chunk is closed and flushed once it holds this many bytes
            (uncompressed).
        compression: ``'zstd'`` (default) or ``'none'``: how each chunk is stored.
        typestore: where message definitions come from (default: ROS 2 Jazzy).
    """

    def __init__(self, path: str | Path, *, custom_data: Mapping[str, str] | None = None,
                 chunk_size_bytes: int = DEFAULT_CHUNK_SIZE_BYTES,
                 compression: str = DEFAULT_CHUNK_COMPRESSION,
                 typestore: Typestore | None = None) -> None:
        self.path = Path(path)
        if chunk_size_bytes < 1:
            raise BagError(f'bag {self.path}: chunk_size_bytes must be >= 1, '
                           f'got {chunk_size_bytes}')
        if compression not in CHUNK_COMPRESSIONS:
            raise BagError(f'bag {self.path}: compression {compression!r} is unknown; expected '
                           f'one of {", ".join(CHUNK_COMPRESSIONS)}')
        self.compression = compression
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
            if compression == 'zstd':
                # STORAGE: the MCAP storage compresses each chunk (rosbags: zstd level 3)
                self._writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
            self._writer.open()
        except WriterError as exc:
            raise BagExistsError(f'bag {self.path}: {exc}') from None
        storage = self._writer.storage
        self.small_chunks = all(hasattr(storage, name) for name in ('bio', 'chunk', 'close_chunk'))
        if compression == 'zstd' and hasattr(storage, 'compressor'):
            storage.compressor = _zstd_with_checksum
        for key, value in (custom_data or {}).items():
            self.set_custom_data(key, value)
        self._write_side_file()
        if self.small_chunks:
            storage.bio.flush()     # the MCAP header: from here on a killed bag is recoverable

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
        if self.small_chunks and writer.storage.chunk.msgs:
            self._close_chunk()     # the messages so far stay before the new channel
        self._connections[topic] = writer.add_connection(
            topic, msgtype, typestore=self._typestore,
            offered_qos_profiles=list(offered_qos_profiles))
        self._counts[topic] = 0
        if self.small_chunks:
            self._write_definitions()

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

    def write_block(self, topic: str, timestamps_ns: Sequence[int], data: bytes | memoryview,
                    size: int) -> None:
        """Write ``len(timestamps_ns)`` messages of ``size`` bytes each, end to end in ``data``.

        The same file as :meth:`write` called for each one (records, chunks, counts), with
        each chunk's MCAP Message records built at once: for the thousands of fixed-size
        messages of a DAQ import, where rosbags' per-message write is most of the time.
        """
        writer = self._open_writer()
        conn = self._connections.get(topic)
        stamps = np.asarray(timestamps_ns, dtype=np.int64).reshape(-1)
        n = len(stamps)
        if len(data) != n * size:
            raise BagError(f'bag {self.path}: topic {topic}: {len(data)} bytes are not {n} '
                           f'messages of {size} bytes')
        # rosbags compresses chunks (STORAGE) or the file (FILE) on close, messages (MESSAGE)
        # one by one in its write(): only that mode needs the per-message path
        if conn is None or not n or stamps.min() < 0 or not self.small_chunks or \
                getattr(writer.compression_mode, 'name', '') == 'MESSAGE':
            for i, stamp in enumerate(stamps.tolist()):      # the checks and errors of write()
                self.write(topic, stamp, data[i * size:(i + 1) * size])
            return
        # Message record (MCAP opcode 0x05): length, channel id, sequence 0, log time,
        # publish time, data; little-endian, as rosbags' storage writes it
        record = 31 + size
        records = np.zeros((n, record), dtype=np.uint8)
        records[:, 0] = 0x05
        records[:, 1:9] = np.array([record - 9], dtype='<u8').view(np.uint8)
        records[:, 9:11] = np.array([conn.id], dtype='<u2').view(np.uint8)
        times = stamps.astype('<u8').view(np.uint8).reshape(n, 8)
        records[:, 15:23] = times
        records[:, 23:31] = times
        records[:, 31:] = np.frombuffer(data, dtype=np.uint8).reshape(n, size)
        blob = records.tobytes()
        stamps_list = stamps.tolist()
        storage = writer.storage
        close_at = min(self._chunk_size, 2**20 + 1)    # rosbags closes past 1 MiB itself
        i = 0
        while i < n:
            chunk = storage.chunk
            start = chunk.bio.tell()
            k = min(n - i, max(1, -(-(close_at - start) // record)))   # to the chunk's end
            part = stamps_list[i:i + k]
            chunk.bio.write(blob[i * record:(i + k) * record])
            chunk.msgs[conn.id].extend(zip(part, range(start, start + k * record, record),
                                           strict=True))
            low, high = min(part), max(part)
            chunk.message_start_time = min(low, chunk.message_start_time)
            chunk.message_end_time = max(high, chunk.message_end_time)
            storage.message_start_time = min(low, storage.message_start_time)
            storage.message_end_time = max(high, storage.message_end_time)
            storage.channel_stats[conn.id] += k
            writer.counts[conn.id] += k
            self._counts[topic] += k
            i += k
            if chunk.bio.tell() >= close_at:
                self._close_chunk()

    def flush(self) -> None:
        """Close the open chunk (if it holds messages) and flush it to the file."""
        if self._writer is not None and self.small_chunks and self._writer.storage.chunk.msgs:
            self._close_chunk()

    def _close_chunk(self) -> None:
        storage = self._writer.storage
        storage.close_chunk()
        storage.bio.flush()

    def _write_definitions(self) -> None:
        """Move the schema/channel records rosbags put in the (message-free) open chunk to
        the file's data section, and flush them: a killed bag then still names its topics.
        """
        storage = self._writer.storage
        records = storage.chunk.bio.getvalue()
        if records:
            storage.bio.write(records)
            storage.chunk.bio = BytesIO()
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
