"""Rebuild a bag's ``metadata.yaml`` from its storage files, as ``ros2 bag reindex`` does.

A bag split over several files (``ros2 bag record --max-bag-size``) whose recorder
was killed has its ``.mcap`` files but no ``metadata.yaml`` (rosbag2 writes it at the
end), and its last file may have no summary and footer. :func:`recover_split_bag`
repairs each damaged file (the complete chunks are kept, the original is kept beside
it as ``<name>.mcap.incomplete``) and writes ``metadata.yaml`` (version 9, files in
rosbag2's order) from what the files hold: topics, types, the publishers' QoS,
type hashes, per-file and total counts and times. Custom data comes from the
writer's side file, the old ``metadata.yaml`` or the files' ``rosbag2`` metadata
record (rosbag2 and rosbags copy the bag metadata there), in that order.
"""
from __future__ import annotations

import json
import shutil
from collections.abc import Callable
from dataclasses import dataclass
from io import StringIO
from pathlib import Path
from typing import TYPE_CHECKING

from mcap.exceptions import McapError
from mcap.reader import make_reader
from ruamel.yaml import YAML, YAMLError

from afv_data.bags.errors import BagError
from afv_data.bags.qos import QosParseError, parse_qos, qos_dicts
from afv_data.bags.reader import _mcap_intact, storage_files
from afv_data.bags.writer import CUSTOM_DATA_SIDE_FILE

if TYPE_CHECKING:  # afv_data.bags.recover imports this module (split bags are sent here)
    from afv_data.bags.recover import RecoveryReport

METADATA_VERSION = 9
INCOMPLETE_SUFFIX = '.incomplete'


@dataclass(frozen=True)
class FileSummary:
    path: Path
    counts: dict[str, int]
    types: dict[str, str]
    qos_text: dict[str, str]
    type_hash: dict[str, str]
    start_ns: int | None
    end_ns: int | None
    rosbag2_metadata: dict[str, str]

    @property
    def message_count(self) -> int:
        return sum(self.counts.values())


def summarise_file(file: Path) -> FileSummary:
    """Topics, counts and times of one complete MCAP file (its summary, else a scan)."""
    counts: dict[str, int] = {}
    types: dict[str, str] = {}
    qos_text: dict[str, str] = {}
    type_hash: dict[str, str] = {}
    start = end = None
    meta: dict[str, str] = {}
    try:
        with file.open('rb') as f:
            reader = make_reader(f)
            summary = reader.get_summary()
            if summary is None or summary.statistics is None:
                raise BagError(f'{file}: no MCAP summary to re-index from')
            for cid, channel in summary.channels.items():
                schema = summary.schemas.get(channel.schema_id)
                msgtype = schema.name if schema is not None else ''
                known = types.setdefault(channel.topic, msgtype)
                if known != msgtype:
                    raise BagError(f'{file}: topic {channel.topic} is recorded as both {known} '
                                   f'and {msgtype}')
                counts[channel.topic] = (counts.get(channel.topic, 0)
                                         + summary.statistics.channel_message_counts.get(cid, 0))
                qos_text.setdefault(channel.topic, channel.metadata.get('offered_qos_profiles', ''))
                type_hash.setdefault(channel.topic, channel.metadata.get('topic_type_hash', ''))
            if summary.statistics.message_count:
                start = summary.statistics.message_start_time
                end = summary.statistics.message_end_time
            for record in reader.iter_metadata():
                if record.name == 'rosbag2':
                    meta = dict(record.metadata)
    except (McapError, OSError, ValueError, KeyError) as exc:
        raise BagError(f'{file}: cannot be re-indexed: {exc}') from None
    return FileSummary(file, counts, types, qos_text, type_hash, start, end, meta)


def _embedded(meta: dict[str, str]) -> dict:
    """The bag metadata a writer copied into the file's ``rosbag2`` record, if any."""
    text = meta.get('serialized_metadata')
    if not text:
        return {}
    try:
        document = YAML(typ='safe').load(text)
    except YAMLError:
        return {}
    if isinstance(document, dict) and 'rosbag2_bagfile_information' in document:
        document = document['rosbag2_bagfile_information']
    return document if isinstance(document, dict) else {}


def _qos_list(text: str) -> list:
    if not str(text).strip():
        return []
    try:
        return qos_dicts(parse_qos(text))
    except QosParseError:       # QoS is advisory; a bad entry must not block the index
        return []


def metadata_document(summaries: list[FileSummary], custom: dict[str, str],
                      ros_distro: str) -> dict:
    """``metadata.yaml`` (version 9) of the files ``summaries``, in their order."""
    topics: dict[str, dict] = {}
    for s in summaries:
        for topic, msgtype in s.types.items():
            entry = topics.setdefault(topic, {'type': msgtype, 'count': 0, 'qos': '',
                                              'hash': ''})
            if entry['type'] != msgtype:
                raise BagError(f'{s.path.parent}: topic {topic} is {entry["type"]} in one file '
                               f'and {msgtype} in {s.path.name}')
            entry['count'] += s.counts.get(topic, 0)
            entry['qos'] = entry['qos'] or s.qos_text.get(topic, '')
            entry['hash'] = entry['hash'] or s.type_hash.get(topic, '')
    starts = [s.start_ns for s in summaries if s.start_ns is not None]
    ends = [s.end_ns for s in summaries if s.end_ns is not None]
    start = min(starts) if starts else 0
    duration = (max(ends) - start) if ends else 0
    return {'rosbag2_bagfile_information': {
        'version': METADATA_VERSION,
        'storage_identifier': 'mcap',
        'duration': {'nanoseconds': duration},
        'starting_time': {'nanoseconds_since_epoch': start},
        'message_count': sum(s.message_count for s in summaries),
        'topics_with_message_count': [
            {'topic_metadata': {'name': topic, 'type': e['type'], 'serialization_format': 'cdr',
                                'offered_qos_profiles': _qos_list(e['qos']),
                                'type_description_hash': e['hash']},
             'message_count': e['count']}
            for topic, e in topics.items()],
        'compression_format': '',
        'compression_mode': '',
        'relative_file_paths': [s.path.name for s in summaries],
        'files': [{'path': s.path.name,
                   'starting_time': {'nanoseconds_since_epoch': s.start_ns or 0},
                   'duration': {'nanoseconds': (s.end_ns - s.start_ns)
                                if s.start_ns is not None else 0},
                   'message_count': s.message_count} for s in summaries],
        'custom_data': dict(custom) or None,
        'ros_distro': ros_distro,
    }}


def write_metadata(path: Path, document: dict) -> None:
    yaml = YAML(typ='safe')
    yaml.default_flow_style = False
    text = StringIO()
    yaml.dump(document, text)
    tmp = path / 'metadata.yaml.tmp'
    tmp.write_text(text.getvalue(), 'utf8')
    tmp.replace(path / 'metadata.yaml')


def _custom_data(path: Path, summaries: list[FileSummary]) -> tuple[dict[str, str], str]:
    side = path / CUSTOM_DATA_SIDE_FILE
    custom: dict[str, str] | None = None
    distro = ''
    if side.exists():
        try:
            custom = {str(k): str(v) for k, v in json.loads(side.read_text('utf8')).items()}
        except (ValueError, AttributeError) as exc:
            raise BagError(f'bag {path}: {side.name} is not a JSON object: {exc}') from None
    old = path / 'metadata.yaml'
    if custom is None and old.exists():
        try:
            info = YAML(typ='safe').load(old.read_text('utf8'))['rosbag2_bagfile_information']
            custom = {str(k): str(v) for k, v in (info.get('custom_data') or {}).items()}
            distro = str(info.get('ros_distro') or '')
        except (YAMLError, KeyError, TypeError, AttributeError, UnicodeDecodeError):
            custom = None
    for s in reversed(summaries):          # the last file knows the most (as reindex does)
        embedded = _embedded(s.rosbag2_metadata)
        distro = distro or s.rosbag2_metadata.get('ROS_DISTRO', '') or str(
            embedded.get('ros_distro') or '')
        if custom is None and embedded.get('custom_data'):
            custom = {str(k): str(v) for k, v in embedded['custom_data'].items()}
    return custom or {}, distro


@dataclass(frozen=True)
class SplitRecovery:
    files: tuple[Path, ...]
    counts: dict[str, int]
    repaired: tuple[Path, ...]          # damaged originals, kept as <name>.mcap.incomplete
    chunks_recovered: int
    bytes_total: int                    # of the damaged files
    bytes_used: int


def recover_split_bag(path: Path, repair_one: Callable[[Path], RecoveryReport]) -> SplitRecovery:
    """Repair the damaged files of the split bag ``path`` and write its ``metadata.yaml``.

    ``repair_one(directory)`` repairs a bag directory holding one damaged ``.mcap`` (the
    single-file :func:`afv_data.bags.recover.recover_bag`); each damaged file is moved
    into a directory of its own for it and back.
    """
    files = [f for f in storage_files(path) if f.suffix == '.mcap']
    if not files:
        raise BagError(f'bag {path}: no .mcap file to re-index')
    repaired: list[Path] = []
    chunks = bytes_total = bytes_used = 0
    for file in files:
        if _mcap_intact(file):
            continue
        kept = file.with_name(file.name + INCOMPLETE_SUFFIX)
        if kept.exists():
            raise BagError(f'bag {path}: {kept.name} exists already (an earlier recovery?); '
                           'move it away first')
        work = path / f'.recovering-{file.stem}'
        if work.exists():
            shutil.rmtree(work)
        work.mkdir()
        try:
            file.replace(work / file.name)
            report = repair_one(work)
            (work / file.name).replace(file)
            (work / (file.name + INCOMPLETE_SUFFIX)).replace(kept)
        except BaseException:
            for name in (file.name + INCOMPLETE_SUFFIX, file.name):   # put the original back
                if (work / name).exists() and not file.exists():
                    (work / name).replace(file)
            raise
        finally:
            shutil.rmtree(work, ignore_errors=True)
        repaired.append(kept)
        chunks += report.chunks_recovered
        bytes_total += report.bytes_total
        bytes_used += report.bytes_used
    summaries = [summarise_file(f) for f in files]
    custom, distro = _custom_data(path, summaries)
    write_metadata(path, metadata_document(summaries, custom, distro))
    (path / CUSTOM_DATA_SIDE_FILE).unlink(missing_ok=True)
    counts: dict[str, int] = {}
    for s in summaries:
        for topic, n in s.counts.items():
            counts[topic] = counts.get(topic, 0) + n
    return SplitRecovery(tuple(files), counts, tuple(repaired), chunks, bytes_total, bytes_used)


def is_split_bag(path: Path) -> bool:
    """A bag directory with more than one ``.mcap`` file (``--max-bag-size``)."""
    return path.is_dir() and sum(1 for f in storage_files(path) if f.suffix == '.mcap') > 1


def _complete(path: Path) -> bool:
    meta = path / 'metadata.yaml'
    if not meta.exists():
        return False
    try:
        info = YAML(typ='safe').load(meta.read_text('utf8'))['rosbag2_bagfile_information']
        listed = sorted(Path(str(p)).name for p in info.get('relative_file_paths') or [])
    except (YAMLError, KeyError, TypeError, AttributeError, UnicodeDecodeError):
        return False
    files = [f for f in storage_files(path) if f.suffix == '.mcap']
    return listed == sorted(f.name for f in files) and all(_mcap_intact(f) for f in files)


def recover_split(path: Path) -> RecoveryReport:
    """:func:`afv_data.bags.recover.recover_bag` for a split bag: a RecoveryReport."""
    # Deferred: recover imports this module to dispatch split bags here.
    from afv_data.bags.recover import RecoveryReport, recover_bag
    files = tuple(f for f in storage_files(path) if f.suffix == '.mcap')
    if _complete(path):
        size = sum(f.stat().st_size for f in files)
        return RecoveryReport(path, files[0], 0, {}, 0, size, size, already_complete=True,
                              files=files)
    result = recover_split_bag(path, recover_bag)
    original = result.repaired[0] if result.repaired else path / 'metadata.yaml'
    return RecoveryReport(path, original, sum(result.counts.values()), result.counts,
                          result.chunks_recovered, result.bytes_total, result.bytes_used,
                          files=result.files, reindexed=True, damaged_files=result.repaired)
