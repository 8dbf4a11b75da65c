"""Repair a bag whose writer was killed (no ``metadata.yaml`` and/or no MCAP summary/footer).

The damaged ``.mcap`` is read with the mcap library's *streaming* reader, record
by record (zstd or lz4 chunks decompressed), up to the last complete chunk (a chunk
is only yielded once it has been read whole, so a half-written chunk at the end is
where reading stops). The messages, their channels, schemas and QoS metadata are
written into a new, complete bag (MCAP with summary, ``metadata.yaml``), its chunks
compressed as the damaged file's were (zstd or none). Nothing is thrown away
silently: the original file is kept next to it as ``<name>.mcap.incomplete``
and :class:`RecoveryReport` says how many bytes at the end could not be used.
The custom data comes from the side file :class:`BagWriter` keeps while open.
"""
from __future__ import annotations

import json
import shutil
from dataclasses import dataclass
from pathlib import Path

from mcap.exceptions import EndOfFile, McapError
from mcap.records import Channel, Chunk, DataEnd, Footer, Message, Schema
from mcap.stream_reader import CRCValidationError, StreamReader, breakup_chunk
from zstandard import ZstdError  # the mcap library's zstd decoder

from afv_data.bags.errors import BagError, BagNotFoundError
from afv_data.bags.qos import QosParseError, parse_qos
from afv_data.bags.writer import CHUNK_COMPRESSIONS, CUSTOM_DATA_SIDE_FILE, BagWriter

INCOMPLETE_SUFFIX = '.incomplete'
MCAP_MAGIC = b'\x89MCAP0\r\n'


@dataclass(frozen=True)
class RecoveryReport:
    path: Path
    original_file: Path            # the damaged file, kept
    message_count: int
    counts: dict[str, int]
    chunks_recovered: int
    bytes_total: int
    bytes_used: int                # up to the end of the last complete record
    already_complete: bool = False
    # a split bag (several .mcap files): all its files, and those that were damaged (kept
    # as <name>.mcap.incomplete); reindexed: metadata.yaml rebuilt from the files
    files: tuple[Path, ...] = ()
    reindexed: bool = False
    damaged_files: tuple[Path, ...] = ()

    @property
    def bytes_lost(self) -> int:
        return self.bytes_total - self.bytes_used


def _find_mcap(path: Path) -> Path:
    if not path.exists():
        raise BagNotFoundError(f'bag {path} does not exist')
    if path.is_file():
        raise BagError(f'bag {path}: expected a bag directory, got a file')
    files = sorted(p for p in path.glob('*.mcap'))
    if len(files) != 1:
        raise BagError(f'bag {path}: expected exactly one .mcap file, found '
                       f'{len(files)} ({", ".join(p.name for p in files) or "none"})')
    return files[0]


def _is_complete(path: Path, mcap: Path) -> bool:
    if not (path / 'metadata.yaml').exists():
        return False
    with mcap.open('rb') as f:
        f.seek(0, 2)
        if f.tell() < 45:
            return False
        f.seek(-8, 2)
        return f.read(8) == b'\x89MCAP0\r\n'


def _qos_profiles(channel: Channel) -> list:
    text = channel.metadata.get('offered_qos_profiles', '')
    if not text.strip():
        return []
    try:
        return parse_qos(text)
    except QosParseError:       # QoS is advisory; a bad entry must not block recovery
        return []


def _complete_end(f, size: int) -> int:
    """Byte offset just after the last MCAP record that is in the file whole.

    0 for a file killed before its magic was written whole (an empty bag: nothing lost).
    """
    f.seek(0)
    magic = f.read(8)
    if magic != MCAP_MAGIC:
        if MCAP_MAGIC.startswith(magic):
            return 0
        raise BagError(f'{getattr(f, "name", "file")}: not an MCAP file (it does not start '
                       'with the MCAP magic bytes); it cannot be recovered')
    end = 8
    while True:
        head = f.read(9)
        if len(head) < 9:
            return end
        length = int.from_bytes(head[1:], 'little')
        if end + 9 + length > size:
            return end
        end += 9 + length
        f.seek(end)


def _chunk_compression(f, end: int) -> str:
    """The compression of the first chunk before byte ``end`` (``'none'`` if no chunk is
    compressed or there is none): the repaired bag keeps the writer's choice.
    """
    pos = 8
    while pos + 9 <= end:
        f.seek(pos)
        head = f.read(9 + 32)
        opcode, length = head[0], int.from_bytes(head[1:9], 'little')
        if opcode == 0x06 and len(head) == 41:
            # chunk: start, end, uncompressed size u64, crc u32, compression (u32 + text)
            name_length = int.from_bytes(head[9 + 28:9 + 32], 'little')
            name = f.read(min(name_length, 16)).decode('ascii', 'replace')
            return name if name in CHUNK_COMPRESSIONS else 'none'
        pos += 9 + length
    return 'none'


class _Limited:
    """A read-only view of a binary file that ends at byte ``limit``."""

    def __init__(self, f, limit: int) -> None:
        self._f, self._limit = f, limit

    def read(self, n: int = -1) -> bytes:
        left = self._limit - self._f.tell()
        if left <= 0:
            return b''
        return self._f.read(left if n is None or n < 0 else min(n, left))


def _custom_data(path: Path) -> dict[str, str]:
    """The custom data :class:`BagWriter` kept in its side file while open ({} if none)."""
    side = path / CUSTOM_DATA_SIDE_FILE
    if not side.exists():
        return {}
    try:
        return {str(k): str(v) for k, v in json.loads(side.read_text('utf8')).items()}
    except (ValueError, AttributeError) as exc:
        raise BagError(f'bag {path}: {side.name} is not a JSON object: {exc}') from None


def _prepare(path: Path, mcap: Path) -> tuple[Path, Path]:
    """``(where the damaged file is kept, the staging bag)``; refuses a second recovery."""
    original = mcap.with_name(mcap.name + INCOMPLETE_SUFFIX)
    if original.exists():
        raise BagError(f'bag {path}: {original.name} exists already (an earlier recovery?); '
                       'move it away first')
    staging = path.with_name(path.name + '.recovering')
    if staging.exists():
        shutil.rmtree(staging)
    return original, staging


class _Copy:
    """The records of the damaged file written into the new bag, counted."""

    def __init__(self, path: Path, writer: BagWriter) -> None:
        self.path, self.writer = path, writer
        self.schemas: dict[int, Schema] = {}
        self.channels: dict[int, Channel] = {}
        self.counts: dict[str, int] = {}
        self.chunks = 0

    def record(self, record) -> None:
        """One top-level record: a chunk's records, or a schema, channel or message."""
        # a chunk's CRC (when it has one) refuses a damaged chunk
        inner = (breakup_chunk(record, validate_crc=True) if isinstance(record, Chunk)
                 else [record])
        for rec in inner:
            if isinstance(rec, Schema):
                self.schemas[rec.id] = rec
            elif isinstance(rec, Channel):
                self._channel(rec)
            elif isinstance(rec, Message):
                self._message(rec)
        if isinstance(record, Chunk):
            self.chunks += 1

    def _channel(self, rec: Channel) -> None:
        self.channels[rec.id] = rec
        schema = self.schemas.get(rec.schema_id)
        if schema is None:
            raise BagError(f'bag {self.path}: channel {rec.topic} refers to '
                           f'unknown schema {rec.schema_id}')
        self.writer.add_topic(rec.topic, schema.name, offered_qos_profiles=_qos_profiles(rec))
        self.counts.setdefault(rec.topic, 0)

    def _message(self, rec: Message) -> None:
        channel = self.channels.get(rec.channel_id)
        if channel is None:
            raise BagError(f'bag {self.path}: message on unknown channel '
                           f'{rec.channel_id} at log time {rec.log_time}')
        self.writer.write(channel.topic, rec.log_time, rec.data)
        self.counts[channel.topic] += 1


def _copy_records(path: Path, mcap: Path, f, used: int, bytes_total: int,
                  copy: _Copy) -> None:
    """Stream the complete records of ``f`` (up to byte ``used``) into ``copy``."""
    reader = StreamReader(_Limited(f, used), emit_chunks=True,
                          record_size_limit=max(bytes_total, 1))
    try:
        for record in reader.records:
            if isinstance(record, (DataEnd, Footer)):
                break
            copy.record(record)
    except EndOfFile:
        pass  # end of the complete records; the rest is reported as bytes_lost
    # RuntimeError: lz4's; CRCValidationError: a chunk whose records are not the
    # ones written
    except (McapError, CRCValidationError, ZstdError, RuntimeError) as exc:
        raise BagError(f'bag {path}: {mcap.name} is damaged before its end: '
                       f'{exc}') from None


def _install(path: Path, mcap: Path, original: Path, staging: Path) -> None:
    """Keep the damaged file as ``original``; move the staging bag's file and metadata in."""
    mcap.replace(original)
    new_mcap = staging / f'{staging.name}.mcap'
    new_mcap.replace(path / mcap.name)
    meta = (staging / 'metadata.yaml').read_text('utf8')
    meta = meta.replace(f'{staging.name}.mcap', mcap.name)
    tmp = path / 'metadata.yaml.tmp'
    tmp.write_text(meta, 'utf8')
    tmp.replace(path / 'metadata.yaml')
    shutil.rmtree(staging)
    (path / CUSTOM_DATA_SIDE_FILE).unlink(missing_ok=True)


def recover_bag(bag: str | Path) -> RecoveryReport:
    """Make the killed bag ``bag`` readable again (idempotent: a complete bag is left alone).

    A split bag (several ``.mcap`` files, ``--max-bag-size``) is re-indexed like
    ``ros2 bag reindex``: damaged files repaired one by one, ``metadata.yaml`` rebuilt
    (:mod:`afv_data.bags.reindex`).
    """
    path = Path(bag)
    # Deferred: reindex imports this module (it reuses RecoveryReport and recover_bag).
    from afv_data.bags.reindex import is_split_bag, recover_split
    if is_split_bag(path):
        return recover_split(path)
    mcap = _find_mcap(path)
    if _is_complete(path, mcap):
        size = mcap.stat().st_size
        return RecoveryReport(path, mcap, 0, {}, 0, size, size, already_complete=True)
    custom = _custom_data(path)
    original, staging = _prepare(path, mcap)
    bytes_total = mcap.stat().st_size
    with mcap.open('rb') as f:
        used = _complete_end(f, bytes_total)
        compression = _chunk_compression(f, used)
        f.seek(0)
        writer = BagWriter(staging, custom_data=custom, compression=compression)
        copy = _Copy(path, writer)
        try:
            _copy_records(path, mcap, f, used, bytes_total, copy)
        finally:
            writer.close()
    _install(path, mcap, original, staging)
    return RecoveryReport(path, original, sum(copy.counts.values()), copy.counts, copy.chunks,
                          bytes_total, min(used, bytes_total))
