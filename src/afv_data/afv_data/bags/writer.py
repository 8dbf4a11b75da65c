"""Write rosbag2 (version 9, MCAP storage) bags from already-serialized CDR messages.

:class:`BagWriter` takes the bytes that rclpy raw subscriptions deliver (or that
``Typestore.serialize_cdr`` makes) by topic name and message type, e.g.
``'sensor_msgs/msg/Imu'``, and writes a bag in rosbag2's layout: a directory with one
``<name>.mcap`` (MCAP profile ``ros2``: schemas ``ros2msg`` from rosbags' type store,
channels with the publishers' ``offered_qos_profiles`` and ``topic_type_hash``, a
``rosbag2`` metadata record) and, at close, ``metadata.yaml`` (version 9) as rosbags'
writer and rosbag2 write it. Only public APIs: the records of the ``mcap`` library
(:mod:`afv_data.bags.mcap_writer`) and rosbags' type store.

Chunks are compressed with zstd by default (``compression='zstd'``; ``'none'`` writes
them as they are): the MCAP storage's own chunk compression, as rosbag2's MCAP presets
``zstd_fast``/``zstd_small`` do it, so ``metadata.yaml`` says ``compression_mode: ''`` and
``compression_format: ''`` (those name rosbag2's file/message compression, not used here)
and every MCAP reader (rosbags, the mcap library, Foxglove) reads the file. zstd's level 3;
a chunk is closed at ``chunk_size_bytes`` of *uncompressed* records, so what a kill can
lose stays the same with or without it. Every chunk carries the CRC32 of its records.

Kill safety: every record is on disk as soon as it can be:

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
"""
from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from io import StringIO
from pathlib import Path
from types import TracebackType

import numpy as np
from rosbags.interfaces import Qos
from rosbags.typesys import Stores, get_typestore
from rosbags.typesys.store import Typestore
from ruamel.yaml import YAML

from afv_data.bag_options import CHUNK_COMPRESSIONS, DEFAULT_CHUNK_COMPRESSION
from afv_data.bags.errors import BagError, BagExistsError, BagTopicError
from afv_data.bags.mcap_writer import McapFileWriter
from afv_data.bags.qos import qos_dicts, qos_text

#: Name of the file (inside the bag directory) that holds the custom data while writing.
CUSTOM_DATA_SIDE_FILE = 'custom_data.partial.json'

DEFAULT_CHUNK_SIZE_BYTES = 64 * 1024
METADATA_VERSION = 9
#: ``metadata.yaml``'s ``ros_distro``, as rosbags' writer put it (bags written before
#: this writer say the same)
ROS_DISTRO = 'rosbags'
MCAP_LIBRARY = 'afv_ride'
#: the first message time of an empty bag in ``metadata.yaml`` (rosbags' and rosbag2's)
_NO_TIME = 2**63 - 1
#: a message definition in IDL form starts so (rosbags' ``generate_msgdef``)
_IDL_PREFIX = '=' * 80 + '\nIDL: '

_TYPESTORE: Typestore | None = None


def jazzy_typestore() -> Typestore:
    """The rosbags type store of ROS 2 Jazzy (shared, created once)."""
    global _TYPESTORE
    if _TYPESTORE is None:
        _TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
    return _TYPESTORE


@dataclass(frozen=True)
class _Topic:
    channel_id: int
    msgtype: str
    type_hash: str
    qos: tuple[Qos, ...]


def _yaml_text(document: object) -> str:
    yaml = YAML(typ='safe')
    yaml.default_flow_style = False
    text = StringIO()
    yaml.dump(document, text)
    return text.getvalue()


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

    #: every record reaches the disk as soon as it can (kept for the recorder, which
    #: warned when the rosbags-based writer could not promise it)
    small_chunks = True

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
        self._typestore = typestore or jazzy_typestore()
        self._custom: dict[str, str] = {}
        self._topics: dict[str, _Topic] = {}
        self._schemas: dict[str, int] = {}
        self._counts: dict[str, int] = {}
        self._start_ns = _NO_TIME
        self._end_ns = 0
        try:
            self.path.mkdir(mode=0o755, parents=True)
        except FileExistsError:
            raise BagExistsError(f'bag {self.path} exists already; refusing to overwrite it '
                                 '(choose another output path or remove it)') from None
        # the MCAP header is on disk from here on: a killed bag is recoverable
        self._mcap: McapFileWriter | None = McapFileWriter(
            self.path / f'{self.path.name}.mcap', chunk_size=int(chunk_size_bytes),
            compression=compression, profile='ros2', library=MCAP_LIBRARY)
        for key, value in (custom_data or {}).items():
            self._check_custom(key, value)
            self._custom[key] = value
        self._write_side_file()

    # --- metadata ---------------------------------------------------------
    def _check_custom(self, key: object, value: object) -> None:
        if not isinstance(key, str) or not isinstance(value, str):
            raise BagError(f'bag {self.path}: custom data must map str to str, '
                           f'got {key!r}: {type(value).__name__}')

    def set_custom_data(self, key: str, value: str) -> None:
        """Store ``key: value`` (both strings) in the bag's custom data."""
        self._check_custom(key, value)
        self._open_writer()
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
        mcap = self._open_writer()
        known = self._topics.get(topic)
        if known is not None:
            if known.msgtype != msgtype:
                raise BagTopicError(f'bag {self.path}: topic {topic} is recorded as '
                                    f'{known.msgtype}, cannot add it again as {msgtype}')
            return
        if msgtype not in self._typestore.fielddefs:
            raise BagTopicError(f'bag {self.path}: topic {topic}: message type {msgtype!r} is '
                                'not in the ROS 2 Jazzy type store (standard interfaces only)')
        mcap.flush()        # the messages so far stay before the new channel
        type_hash = self._typestore.hash_rihs01(msgtype)
        schema_id = self._schemas.get(msgtype)
        if schema_id is None:
            msgdef, _ = self._typestore.generate_msgdef(msgtype, ros_version=2)
            encoding = 'ros2idl' if msgdef.startswith(_IDL_PREFIX) else 'ros2msg'
            schema_id = self._schemas[msgtype] = mcap.add_schema(msgtype, encoding,
                                                                 msgdef.encode())
        profiles = tuple(offered_qos_profiles)
        channel_id = mcap.add_channel(topic, 'cdr', schema_id, {
            'offered_qos_profiles': qos_text(profiles), 'topic_type_hash': type_hash})
        self._topics[topic] = _Topic(channel_id, msgtype, type_hash, profiles)
        self._counts[topic] = 0

    def _topic(self, topic: str) -> _Topic:
        known = self._topics.get(topic)
        if known is None:
            raise BagTopicError(f'bag {self.path}: topic {topic} was not added '
                                f'(known: {sorted(self._topics) or "none"})')
        return known

    def write(self, topic: str, timestamp_ns: int, data: bytes | bytearray | memoryview) -> None:
        """Write one serialized (CDR) message received at ``timestamp_ns`` on ``topic``."""
        mcap = self._open_writer()
        known = self._topic(topic)
        if timestamp_ns < 0:
            raise BagError(f'bag {self.path}: topic {topic}: negative timestamp {timestamp_ns} ns')
        stamp = int(timestamp_ns)
        mcap.add_message(known.channel_id, stamp, bytes(data))
        self._counted(topic, 1, stamp, stamp)

    def write_block(self, topic: str, timestamps_ns: Sequence[int], data: bytes | memoryview,
                    size: int) -> None:
        """Write ``len(timestamps_ns)`` messages of ``size`` bytes each, end to end in ``data``.

        The same file as :meth:`write` called for each one (records, chunks, counts), with
        each chunk's MCAP Message records built at once: for the thousands of fixed-size
        messages of a DAQ import.
        """
        mcap = self._open_writer()
        stamps = np.asarray(timestamps_ns, dtype=np.int64).reshape(-1)
        n = len(stamps)
        if len(data) != n * size:
            raise BagError(f'bag {self.path}: topic {topic}: {len(data)} bytes are not {n} '
                           f'messages of {size} bytes')
        if not n:
            return
        known = self._topic(topic)
        negative = np.flatnonzero(stamps < 0)
        if len(negative):       # as write() one by one: the messages before it, then the error
            first = int(negative[0])
            self.write_block(topic, stamps[:first], data[:first * size], size)
            raise BagError(f'bag {self.path}: topic {topic}: negative timestamp '
                           f'{int(stamps[first])} ns')
        mcap.add_messages(known.channel_id, stamps, data, size)
        self._counted(topic, n, int(stamps.min()), int(stamps.max()))

    def _counted(self, topic: str, n: int, low: int, high: int) -> None:
        self._counts[topic] += n
        self._start_ns = min(self._start_ns, low)
        self._end_ns = max(self._end_ns, high)

    def flush(self) -> None:
        """Close the open chunk (if it holds messages) and write it to the file."""
        if self._mcap is not None:
            self._mcap.flush()

    @property
    def counts(self) -> dict[str, int]:
        """Messages written so far, per topic."""
        return dict(self._counts)

    @property
    def topics(self) -> dict[str, str]:
        """Registered topics and their message types."""
        return {t: known.msgtype for t, known in self._topics.items()}

    # --- life cycle -------------------------------------------------------
    @property
    def closed(self) -> bool:
        return self._mcap is None

    def _open_writer(self) -> McapFileWriter:
        if self._mcap is None:
            raise BagError(f'bag {self.path} is closed')
        return self._mcap

    def _metadata(self) -> dict:
        """``rosbag2_bagfile_information`` as ``metadata.yaml`` will hold it (version 9, with
        the keys, order and values of rosbags' writer).
        """
        count = sum(self._counts.values())
        duration = max(0, self._end_ns - self._start_ns)
        name = f'{self.path.name}.mcap'
        return {
            'version': METADATA_VERSION,
            'storage_identifier': 'mcap',
            'relative_file_paths': [name],
            'duration': {'nanoseconds': duration},
            'starting_time': {'nanoseconds_since_epoch': self._start_ns},
            'message_count': count,
            'topics_with_message_count': [
                {'topic_metadata': {'name': topic, 'type': known.msgtype,
                                    'serialization_format': 'cdr',
                                    'offered_qos_profiles': qos_dicts(known.qos),
                                    'type_description_hash': known.type_hash},
                 'message_count': self._counts[topic]}
                for topic, known in self._topics.items()],
            'compression_format': '',
            'compression_mode': '',
            'files': [{'path': name, 'starting_time': {'nanoseconds_since_epoch': self._start_ns},
                       'duration': {'nanoseconds': duration}, 'message_count': count}],
            'custom_data': dict(self._custom) or None,
            'ros_distro': ROS_DISTRO,
        }

    def close(self) -> None:
        """Write the MCAP summary and ``metadata.yaml`` (idempotent)."""
        mcap, self._mcap = self._mcap, None
        if mcap is None:
            return
        info = self._metadata()
        # the bag's metadata in the file too, as rosbag2 and rosbags put it there
        mcap.add_metadata('rosbag2', {'serialized_metadata': _yaml_text(info).strip()})
        mcap.finish()
        meta = self.path / 'metadata.yaml'
        tmp = meta.with_suffix('.yaml.tmp')
        tmp.write_text(_yaml_text({'rosbag2_bagfile_information': info}), 'utf8')
        tmp.replace(meta)
        (self.path / CUSTOM_DATA_SIDE_FILE).unlink(missing_ok=True)

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()
