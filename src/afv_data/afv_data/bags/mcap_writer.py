"""An MCAP file written record by record, every record on disk as soon as it is complete.

The records are the ``mcap`` library's (:mod:`mcap.records`, serialised by its own
``write``); what this module adds is *when* they reach the file, which
:class:`mcap.writer.Writer` does not promise: it keeps schema and channel records in
the open chunk (a writer killed before its first chunk leaves no topics) and has no
bulk path (``add_message`` costs ~4 µs a message, a third more time for the DAQ import).
Here:

* the header is written when the file is created;
* a schema or channel record when it is added, in the data section outside chunks (as
  the MCAP specification allows);
* a chunk (and its message indexes) once its records reach ``chunk_size`` bytes,
  uncompressed, or when :meth:`McapFileWriter.flush` is called;
* the summary (schemas, channels, statistics, chunk and metadata indexes, summary
  offsets) and footer at :meth:`McapFileWriter.finish`.

The file is unbuffered: a record is handed to the OS by one ``write`` the moment it is
complete, so a process killed at any moment loses at most the open chunk. Each chunk
carries the CRC32 of its uncompressed records, and zstd frames also their content
checksum, so a damaged chunk is refused by readers (rosbags and the mcap library check
the CRC) rather than read as altered messages.

:meth:`McapFileWriter.add_messages` builds the Message records of many fixed-size
messages at once with numpy; tests check its bytes against the library's
:class:`mcap.records.Message` serialisation.
"""
from __future__ import annotations

import sys
import zlib
from collections.abc import Mapping
from pathlib import Path

import numpy as np
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (
    Channel,
    Chunk,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    Message,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
    SummaryOffset,
)

if sys.version_info >= (3, 14):     # the zstd rosbags itself uses
    from compression import zstd
else:
    from backports import zstd

MCAP_MAGIC = b'\x89MCAP0\r\n'
#: Chunk compressions: name in the chunk record ('' for none).
COMPRESSIONS = {'zstd': 'zstd', 'none': ''}
#: zstd frames with a content checksum (xxhash64, 4 bytes a chunk), zstd's default level 3
_ZSTD_OPTIONS = {zstd.CompressionParameter.checksum_flag: 1}
#: Message record: opcode u8, length u64, channel id u16, sequence u32, log and publish
#: time u64, then the data
_MESSAGE_HEAD = 1 + 8 + 2 + 4 + 8 + 8


def _record(record) -> bytes:
    builder = RecordBuilder()
    record.write(builder)
    return bytes(builder.end())


def message_records(channel_id: int, log_times: np.ndarray, data: bytes | memoryview,
                    size: int) -> bytes:
    """Message records of ``len(log_times)`` messages of ``size`` bytes each, end to end:
    sequence 0, publish time = log time (as rosbag2 writes them).
    """
    n = len(log_times)
    record = _MESSAGE_HEAD + size
    table = np.zeros((n, record), dtype=np.uint8)
    table[:, 0] = int(Opcode.MESSAGE)
    table[:, 1:9] = np.array([record - 9], dtype='<u8').view(np.uint8)
    table[:, 9:11] = np.array([channel_id], dtype='<u2').view(np.uint8)
    log = np.asarray(log_times, dtype='<u8').view(np.uint8).reshape(n, 8)
    table[:, 15:23] = log
    table[:, 23:31] = log
    table[:, 31:] = np.frombuffer(data, dtype=np.uint8).reshape(n, size)
    return table.tobytes()


def message_index_record(channel_id: int, log_times: list[int], offsets: list[int]) -> bytes:
    """The MessageIndex record of one channel in a chunk (what
    :class:`mcap.records.MessageIndex` writes, built with numpy).
    """
    pairs = np.empty((len(log_times), 2), dtype='<u8')
    pairs[:, 0] = log_times
    pairs[:, 1] = offsets
    body = pairs.tobytes()
    head = (bytes([int(Opcode.MESSAGE_INDEX)]) + (2 + 4 + len(body)).to_bytes(8, 'little')
            + channel_id.to_bytes(2, 'little') + len(body).to_bytes(4, 'little'))
    return head + body


class _OpenChunk:
    """The records of the chunk being filled (pieces joined when it is written), and
    their index.
    """

    def __init__(self) -> None:
        self.pieces: list[bytes | memoryview] = []
        self.size = 0
        self.index: dict[int, tuple[list[int], list[int]]] = {}
        self.start_ns = 2**64
        self.end_ns = -1

    def add(self, channel_id: int, log_times: list[int], offsets: range,
            records: bytes | memoryview) -> None:
        times, at = self.index.setdefault(channel_id, ([], []))
        times.extend(log_times)
        at.extend(offsets)
        self.start_ns = min(self.start_ns, min(log_times))
        self.end_ns = max(self.end_ns, max(log_times))
        self.pieces.append(records)
        self.size += len(records)


class McapFileWriter:
    """A new MCAP file at ``path`` (must not exist), chunked and written as it goes.

    Args:
        path: the file to create.
        chunk_size: a chunk is closed once its records reach this many bytes (uncompressed).
        compression: ``'zstd'`` or ``'none'``.
        profile, library: the header's fields.
    """

    def __init__(self, path: Path, *, chunk_size: int, compression: str, profile: str,
                 library: str) -> None:
        if compression not in COMPRESSIONS:
            raise ValueError(f'compression {compression!r}: expected one of '
                             f'{", ".join(COMPRESSIONS)}')
        self.path = Path(path)
        self._chunk_size = int(chunk_size)
        self._compression = compression
        # one context for every chunk (the same frames as zstd.compress, its tables reused)
        self._zstd = zstd.ZstdCompressor(options=_ZSTD_OPTIONS)
        self._file = self.path.open('xb', buffering=0)
        self._schemas: dict[int, Schema] = {}
        self._channels: dict[int, Channel] = {}
        self._chunk = _OpenChunk()
        self._chunk_indexes: list[ChunkIndex] = []
        self._metadata_indexes: list[MetadataIndex] = []
        self._counts: dict[int, int] = {}
        self._start_ns = 2**64
        self._end_ns = -1
        self._write(MCAP_MAGIC + _record(Header(profile=profile, library=library)))

    # --- the file -----------------------------------------------------------------------
    def _write(self, data: bytes | bytearray) -> None:
        """Hand ``data`` to the OS now (an unbuffered file may take it in parts)."""
        view = memoryview(data)
        while view:
            view = view[self._file.write(view):]

    # --- definitions --------------------------------------------------------------------
    def add_schema(self, name: str, encoding: str, data: bytes) -> int:
        schema = Schema(id=len(self._schemas) + 1, name=name, encoding=encoding, data=data)
        self._schemas[schema.id] = schema
        self._write(_record(schema))
        return schema.id

    def add_channel(self, topic: str, message_encoding: str, schema_id: int,
                    metadata: Mapping[str, str]) -> int:
        channel = Channel(id=len(self._channels) + 1, topic=topic,
                          message_encoding=message_encoding, schema_id=schema_id,
                          metadata=dict(metadata))
        self._channels[channel.id] = channel
        self._counts[channel.id] = 0
        self._write(_record(channel))
        return channel.id

    # --- messages -----------------------------------------------------------------------
    def add_message(self, channel_id: int, log_time: int, data: bytes) -> None:
        """One message (sequence 0, publish time = log time)."""
        record = _record(Message(channel_id=channel_id, sequence=0, log_time=log_time,
                                 publish_time=log_time, data=bytes(data)))
        start = self._chunk.size
        self._add(channel_id, [log_time], range(start, start + 1), record)

    def add_messages(self, channel_id: int, log_times: np.ndarray, data: bytes | memoryview,
                     size: int) -> None:
        """``len(log_times)`` messages of ``size`` bytes each, end to end in ``data``: the
        same records and chunks as :meth:`add_message` for each one.
        """
        times = np.asarray(log_times, dtype=np.int64).reshape(-1)
        record = _MESSAGE_HEAD + size
        blob = memoryview(message_records(channel_id, times, data, size))
        stamps = times.tolist()
        i, n = 0, len(times)
        while i < n:            # fill the open chunk to its end, close it, go on
            start = self._chunk.size
            k = min(n - i, max(1, -(-(self._chunk_size - start) // record)))
            self._add(channel_id, stamps[i:i + k], range(start, start + k * record, record),
                      blob[i * record:(i + k) * record])
            i += k

    def _add(self, channel_id: int, log_times: list[int], offsets: range,
             records: bytes | memoryview) -> None:
        if channel_id not in self._channels:
            raise ValueError(f'channel {channel_id} was not added')
        self._chunk.add(channel_id, log_times, offsets, records)
        self._counts[channel_id] += len(log_times)
        self._start_ns = min(self._start_ns, self._chunk.start_ns)
        self._end_ns = max(self._end_ns, self._chunk.end_ns)
        if self._chunk.size >= self._chunk_size:
            self.flush()

    def flush(self) -> None:
        """Write the open chunk and its message indexes, if it holds messages."""
        chunk, self._chunk = self._chunk, _OpenChunk()
        if not chunk.index:
            return
        raw = b''.join(chunk.pieces)
        data = (self._zstd.compress(raw, mode=zstd.ZstdCompressor.FLUSH_FRAME)
                if self._compression == 'zstd' else raw)
        record = _record(Chunk(message_start_time=chunk.start_ns,
                               message_end_time=chunk.end_ns, uncompressed_size=len(raw),
                               uncompressed_crc=zlib.crc32(raw),
                               compression=COMPRESSIONS[self._compression], data=data))
        start = self._file.tell()
        offsets, indexes = {}, bytearray()
        for channel_id, (times, at) in chunk.index.items():
            offsets[channel_id] = start + len(record) + len(indexes)
            indexes += message_index_record(channel_id, times, at)
        self._write(record + indexes)       # one write: the chunk and its index
        self._chunk_indexes.append(ChunkIndex(
            message_start_time=chunk.start_ns, message_end_time=chunk.end_ns,
            chunk_start_offset=start, chunk_length=len(record),
            message_index_offsets=offsets, message_index_length=len(indexes),
            compression=COMPRESSIONS[self._compression], compressed_size=len(data),
            uncompressed_size=len(raw)))

    # --- the end ------------------------------------------------------------------------
    def add_metadata(self, name: str, data: Mapping[str, str]) -> None:
        self.flush()
        record = _record(Metadata(name=name, metadata=dict(data)))
        self._metadata_indexes.append(MetadataIndex(offset=self._file.tell(),
                                                    length=len(record), name=name))
        self._write(record)

    def finish(self) -> None:
        """Close the open chunk, write the summary and footer, close the file."""
        self.flush()
        self._write(_record(DataEnd(data_section_crc=0)))
        summary_start = self._file.tell()
        messages = sum(self._counts.values())
        statistics = Statistics(
            message_count=messages, schema_count=len(self._schemas),
            channel_count=len(self._channels), attachment_count=0,
            metadata_count=len(self._metadata_indexes), chunk_count=len(self._chunk_indexes),
            message_start_time=self._start_ns if messages else 0,
            message_end_time=self._end_ns if messages else 0,
            channel_message_counts=dict(self._counts))
        groups = [(Opcode.SCHEMA, list(self._schemas.values())),
                  (Opcode.CHANNEL, list(self._channels.values())),
                  (Opcode.STATISTICS, [statistics]),
                  (Opcode.CHUNK_INDEX, self._chunk_indexes),
                  (Opcode.METADATA_INDEX, self._metadata_indexes)]
        summary, offsets = bytearray(), bytearray()
        for opcode, records in groups:
            if records:
                group = b''.join(_record(r) for r in records)
                offsets += _record(SummaryOffset(group_opcode=opcode,
                                                 group_start=summary_start + len(summary),
                                                 group_length=len(group)))
                summary += group
        offset_start = summary_start + len(summary)
        summary += offsets
        # the footer's CRC covers the summary and the footer's fields before the CRC
        footer_head = (bytes([int(Opcode.FOOTER)]) + (8 + 8 + 4).to_bytes(8, 'little')
                       + summary_start.to_bytes(8, 'little') + offset_start.to_bytes(8, 'little'))
        footer = _record(Footer(summary_start=summary_start, summary_offset_start=offset_start,
                                summary_crc=zlib.crc32(footer_head, zlib.crc32(summary))))
        self._write(bytes(summary) + footer + MCAP_MAGIC)
        self._file.close()
