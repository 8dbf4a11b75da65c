"""Import a seat-accelerometer ASCII recording into a rosbag2 MCAP bag (no rclpy).

Two passes, both streaming in blocks (bounded memory for files of any size): pass 1
reads the text once (:mod:`.ascii_file`: pyarrow's C parser, the careful reader for
what it refuses), validates and finds the sample rate, the mean (offset) and the
clipping, and keeps the acceleration values as raw float64 in an anonymous temporary
file (8 bytes per sample, beside the bag; gone when the import ends, however it ends);
pass 2 reads them back, converts to m/s^2, removes the offset, low-passes
(zero-phase), resamples to the publication rate and writes ``sensor_msgs/Imu`` on
``/daq/seat/imu`` (vertical acceleration in ``linear_acceleration.z``, orientation and
angular velocity marked unknown with covariance[0] = -1, frame ``crew_seat``, header
stamp = log time = recording start + sample time; serialized and written
:data:`WRITE_BATCH` messages at a time, :mod:`.imu_records`). The recording's
provenance and processing go into the bag's custom data, with how the time column
was chosen (``time_column``: ``given``, ``detected`` with ``time_column_note``
saying why, or ``none``) and which column is the acceleration (``value_column``,
0-based, of ``source_columns``, with ``value_column_note`` saying why).

Nothing is labelled as more than it is: the custom data says ``completeness``
(:data:`afv_data.bags.completeness.COMPLETE`, ``INTERRUPTED``, or ``UNFINISHED``
while writing, which is what a killed import's recovered bag keeps) with
``samples_written`` and ``samples_expected`` (messages). SIGINT/SIGTERM stop the
import between two messages (``should_stop``, by default the process's
:class:`~afv_interfaces.executables.StopRequest`): the bag is closed, marked
``interrupted`` with the true counts, and :class:`ImportInterrupted` is raised
(before the bag exists: nothing is written). Any error after the bag was created
removes it (it is this import's own, half-written output; the source file is
untouched), so a failed import leaves nothing behind.

Values are refused beyond what any accelerometer measures
(:data:`MAX_ACCELERATION_M_S2`), or beyond the sensor range the caller declares
(``full_scale``), with the file, line and value.
"""
from __future__ import annotations

import errno
import json
import math
import os
import shutil
import sys
import tempfile
import warnings
from collections.abc import Callable, Iterator
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from afv_data.bags.completeness import (
    COMPLETE,
    COMPLETENESS_KEY,
    INTERRUPTED,
    UNFINISHED,
    mark_complete,
    mark_interrupted,
)
from afv_data.bags.messages import IMU_TYPE
from afv_data.bags.writer import BagWriter
from afv_data.daq import ascii_file
from afv_data.daq.conditioning import Conditioning, condition_blocks, output_length
from afv_data.daq.errors import DaqError, DaqFileError, DaqWarning, ImportInterrupted
from afv_data.daq.imu_records import ImuRecords
from afv_data.daq.options import DAQ_IMU_TOPIC, SEAT_FRAME, ImportOptions  # noqa: F401 - ours too
from afv_data.daq.units import STANDARD_GRAVITY, normalise_units, scale_to_si
from afv_interfaces.executables import StopRequest, signal_name

#: plausible sample rates of a seat-vibration DAQ (outside: error)
MIN_SAMPLE_RATE_HZ = 10.0
MAX_SAMPLE_RATE_HZ = 10e6
#: no accelerometer measures more: the largest shock accelerometers reach about 200 000 g
MAX_ACCELERATION_M_S2 = 2e6
#: ROS 2 time (builtin_interfaces/Time) keeps seconds in an int32: the last stamp a bag can hold
MAX_STAMP_NS = (2**31 - 1) * 1_000_000_000
#: messages serialized and written at once (a signal waits at most this many)
WRITE_BATCH = 1024
#: conditioning windows processed at once, in threads (scipy releases the GIL)
CONDITION_WORKERS = max(1, min(2, os.cpu_count() or 1))
#: MCAP chunk of the import's bag: fewer chunk closes than the recorder's 64 KiB (a killed
#: import is 'unfinished' whatever it loses; this is at most ~1500 messages of it)
CHUNK_BYTES = 512 * 1024


@dataclass
class ImportReport:
    source: str
    bag: str
    topic: str
    header_lines: int
    blank_lines: int
    sample_count: int
    sample_rate_hz: float
    duration_s: float
    published_count: int
    publish_rate_hz: float
    offset_removed: float                     # m/s^2
    recording_start_ns: int
    warnings: list[str] = field(default_factory=list)
    custom_data: dict[str, str] = field(default_factory=dict)
    samples_expected: int = 0                 # messages the whole record gives
    completeness: str = COMPLETE              # or INTERRUPTED (then published < expected)
    interrupted_by: str | None = None         # 'SIGINT' / 'SIGTERM'
    time_column: bool = False                 # column 1 was read as time (given or detected)
    time_column_note: str | None = None       # why, when it was detected
    source_columns: int = 1                   # columns of the file
    value_column: int = 0                     # 0-based column read as the acceleration
    value_column_note: str = ''               # why that one (ascii_file.value_column_note)

    def to_dict(self) -> dict:
        return asdict(self)


def _check_rate(path: Path, rate: float, options: ImportOptions) -> None:
    if not (math.isfinite(rate) and MIN_SAMPLE_RATE_HZ <= rate <= MAX_SAMPLE_RATE_HZ):
        raise DaqFileError(path, None, f'implausible sample rate {rate:.6g} Hz (expected '
                           f'{MIN_SAMPLE_RATE_HZ:g} Hz to {MAX_SAMPLE_RATE_HZ:g} Hz)')
    if options.cutoff_hz >= 0.5 * rate:
        raise DaqFileError(path, None, f'implausible sample rate {rate:.6g} Hz for a '
                           f'{options.cutoff_hz:g} Hz low-pass (needs more than '
                           f'{2 * options.cutoff_hz:g} Hz)')


def value_limit(units: str, scale: float, full_scale: float | None) -> ascii_file.ValueLimit:
    """The largest credible |reading| in file units: physical, or the declared range if lower."""
    physical = MAX_ACCELERATION_M_S2 / scale
    what = (f"any accelerometer's range ({MAX_ACCELERATION_M_S2:g} m/s^2, "
            f'{MAX_ACCELERATION_M_S2 / STANDARD_GRAVITY:.0f} g)')
    if full_scale is None:
        return ascii_file.ValueLimit(physical, what)
    if not (math.isfinite(full_scale) and full_scale > 0.0):
        raise DaqError(f'full_scale (the sensor range) must be a positive number in the file\'s '
                       f'units ({units}), got {full_scale!r}')
    if full_scale > physical:
        raise DaqError(f'full_scale {full_scale:g} {units} is beyond {what}')
    return ascii_file.ValueLimit(full_scale, f'the declared sensor range {full_scale:g} {units}')


def _check_stamps(path: Path, scan: ascii_file.ScanResult, first_ns: int, last_ns: int,
                  start_given: bool) -> None:
    """Every stamp must be a ROS 2 time: 0 .. 2038-01-19 (int32 seconds)."""
    if 0 <= first_ns and last_ns <= MAX_STAMP_NS:
        return
    where = scan.layout.first_data_line if scan.first_time_s else None
    start = 'the given start' if start_given else "the file's modification time"
    raise DaqFileError(path, where, f'stamps from {first_ns * 1e-9:.6g} s to {last_ns * 1e-9:.6g}'
                       f' s since 1970 ({start} + the time column from {scan.first_time_s:.6g}'
                       ' s) are outside ROS 2 time (0 to 2^31 - 1 s); if the time column is '
                       'absolute (s since 1970), pass --start-time-ns 0 (recording_start_ns=0)')


def import_recording(source: str | Path, bag: str | Path, options: ImportOptions | None = None,
                     *, should_stop: Callable[[int], int | None] | None = None) -> ImportReport:
    """Validate, condition and write ``source`` into the new bag ``bag``; see the module doc.

    ``should_stop(messages written)`` is polled between messages (and between blocks of
    the first pass) and returns the number of the signal that asks to stop, or None.
    Without it, SIGINT and SIGTERM are only recorded for the duration of the call (main
    thread), by the process's stop request (:class:`afv_interfaces.executables.StopRequest`).
    Raises :class:`ImportInterrupted` when stopped.
    """
    if should_stop is not None:
        return _import(source, bag, options or ImportOptions(), should_stop)
    with StopRequest() as stop:
        return _import(source, bag, options or ImportOptions(), stop)


def _import(source: str | Path, bag: str | Path, options: ImportOptions,
            should_stop: Callable[[int], int | None]) -> ImportReport:
    path = Path(source)
    bag = Path(bag)
    units = normalise_units(options.units)
    scale = scale_to_si(units, options.sensitivity_mv_per_g)
    limit = value_limit(units, scale, options.full_scale)
    if options.sample_rate_hz is not None:
        _check_rate(path, options.sample_rate_hz, options)
    check_output_path(bag)
    if path.is_dir():
        raise DaqFileError(path, None, 'is a directory; a recording file was expected (give '
                           'the file inside it)')
    if not path.is_file():
        raise DaqFileError(path, None, 'file does not exist')

    size = path.stat().st_size
    progress = sys.stderr.isatty() if options.progress is None else options.progress
    from tqdm import tqdm
    with tqdm(total=2 * size, unit='B', unit_scale=True, desc=f'import {path.name}',
              file=sys.stderr, disable=not progress, leave=False) as bar:

        def scanned(n_bytes: int) -> None:
            bar.update(n_bytes)
            stop = should_stop(0)
            if stop:
                raise ImportInterrupted(path, stop)

        # the values of pass 1 for pass 2: an unnamed file, on the bag's file system (not a
        # tmpfs /tmp, which would be memory), removed by the OS however the import ends
        with tempfile.TemporaryFile(prefix='afv-daq-import-', dir=_spill_dir(bag)) as spill:
            scan = ascii_file.scan_file(
                path, sample_rate_hz=options.sample_rate_hz, time_column=options.time_column,
                value_column=options.value_column, jitter_tolerance=options.jitter_tolerance,
                clip_run_length=options.clip_run_length, block_lines=options.block_lines,
                on_bytes=scanned, value_limit=limit,
                on_values=lambda x: spill.write(np.ascontiguousarray(x, dtype=np.float64)))
            return _condition_and_write(path, bag, options, should_stop, bar, size, scan,
                                        units, scale, spill)


def check_output_path(bag: Path) -> None:
    """Refuse, before any work, an output bag that exists or cannot be created there.

    The bag's missing parent directories are created by the writer, so the test is on the
    nearest ancestor that exists: it must be a directory in which a directory can be made
    (tried: permission bits say nothing to root, and nothing to /proc or a read-only mount).
    The probe directory is removed again: a refused import leaves nothing behind.
    """
    if bag.exists() or bag.is_symlink():
        raise DaqError(f'bag {bag} exists already; refusing to overwrite it')
    ancestor = next((folder for folder in (bag.absolute().parent, *bag.absolute().parents)
                     if folder.exists()), Path('/'))
    where = '' if ancestor == bag.absolute().parent else ' (its nearest existing parent)'
    if not ancestor.is_dir():
        raise DaqError(f'output bag {bag}: {ancestor}{where} is not a directory; choose '
                       'another output path (--out)')
    try:
        probe = tempfile.mkdtemp(prefix='.afv-daq-probe-', dir=ancestor)
    except OSError as exc:
        reason = _CREATE_ERRORS.get(exc.errno, exc.strerror or str(exc))
        raise DaqError(f'output bag {bag}: cannot create a directory in {ancestor}{where}: '
                       f'{reason}; choose a writable place (--out)') from None
    os.rmdir(probe)


#: why a directory cannot be made, for the errors whose own text misleads there
_CREATE_ERRORS = {errno.EACCES: 'permission denied', errno.EPERM: 'permission denied',
                  errno.EROFS: 'read-only file system',
                  errno.ENOENT: 'its file system takes no new directories'}


def _spill_dir(bag: Path) -> Path:
    """The bag's parent directory, or its nearest ancestor that exists."""
    for folder in (bag.parent.absolute(), *bag.parent.absolute().parents):
        if folder.is_dir():
            return folder
    return Path.cwd()           # pragma: no cover - the root always exists


@dataclass(frozen=True)
class _Plan:
    """What pass 2 will do: the conditioning, and the stamps and message count it gives."""

    conditioning: Conditioning
    offset: float                 # m/s^2, removed from every sample
    publish_rate: float           # Hz
    start_ns: int                 # the recording's start
    first_ns: int                 # the first message's stamp
    expected: int                 # messages the whole record gives


def _record_warnings(path: Path, scan: ascii_file.ScanResult,
                     options: ImportOptions) -> list[DaqWarning]:
    """The scan's warnings, and a publish rate above the recording's."""
    found = list(scan.warnings)
    if options.publish_rate_hz > scan.sample_rate_hz:
        found.append(DaqWarning(path, None, f'publish rate {options.publish_rate_hz:g} Hz is '
                                f'above the recording rate {scan.sample_rate_hz:g} Hz '
                                '(upsampling adds no information)'))
    return found


def _plan(path: Path, scan: ascii_file.ScanResult, options: ImportOptions,
          scale: float) -> _Plan:
    """The conditioning and stamps of the whole record; refuses too few samples or stamps
    outside ROS 2 time.
    """
    offset = scan.mean * scale if options.remove_offset else 0.0
    conditioning = Conditioning(scan.sample_rate_hz, options.cutoff_hz, options.order,
                                options.publish_rate_hz, offset)
    if scan.sample_count < conditioning.min_samples:
        raise DaqFileError(path, None, f'{scan.sample_count} samples are too few for the '
                           f'order-{options.order} zero-phase low-pass (it needs at least '
                           f'{conditioning.min_samples}); import a longer recording or '
                           'lower --order')
    up, down = conditioning.ratio
    publish_rate = scan.sample_rate_hz * up / down
    start_ns = (options.recording_start_ns if options.recording_start_ns is not None
                else path.stat().st_mtime_ns)
    first_ns = start_ns + round(scan.first_time_s * 1e9)
    expected = output_length(scan.sample_count, conditioning)
    _check_stamps(path, scan, first_ns, first_ns + round((expected - 1) * 1e9 / publish_rate),
                  options.recording_start_ns is not None)
    return _Plan(conditioning, offset, publish_rate, start_ns, first_ns, expected)


def _custom_data(path: Path, size: int, scan: ascii_file.ScanResult, options: ImportOptions,
                 units: str, plan: _Plan, found: list[DaqWarning]) -> dict[str, str]:
    """The bag's custom data: the recording's provenance and processing (module docstring)."""
    up, down = plan.conditioning.ratio
    return {
        'source_file': str(path.resolve()),
        'source_size_bytes': str(size),
        'sensor': options.sensor,
        'location': options.location,
        'frame_id': options.frame_id,
        'topic': options.topic,
        'original_rate_hz': repr(scan.sample_rate_hz),
        'publish_rate_hz': repr(plan.publish_rate),
        'resample': f'scipy.signal.resample_poly up={up} down={down}',
        'filter': (f'Butterworth low-pass, order {options.order}, cutoff {options.cutoff_hz:g}'
                   ' Hz, zero-phase (scipy.signal.sosfiltfilt)'),
        'cutoff_hz': repr(float(options.cutoff_hz)),
        'filter_order': str(options.order),
        'units': units,
        'sensitivity_mv_per_g': ('' if options.sensitivity_mv_per_g is None
                                 else repr(float(options.sensitivity_mv_per_g))),
        'full_scale': '' if options.full_scale is None else repr(float(options.full_scale)),
        'published_units': 'm/s^2',
        'offset_removed_m_s2': repr(plan.offset),
        'offset_method': 'mean of the whole record' if options.remove_offset else 'none',
        'header_lines': str(scan.layout.header_lines),
        # samples of the source file (at original_rate_hz); messages: samples_*
        'source_sample_count': str(scan.sample_count),
        'recording_start_ns': str(plan.start_ns),
        'recording_start_source': ('given' if options.recording_start_ns is not None
                                   else 'file modification time'),
        'warnings': json.dumps([str(w) for w in found]),
        # column 1 as time [s]: 'given' (time_column=True), 'detected' (why: the note), 'none'
        'time_column': (('given' if options.time_column else 'detected') if scan.time_column
                        else 'none'),
        'time_column_note': scan.time_column_note or '',
        # the acceleration column, 0-based, of how many, and why (given, only, last)
        'value_column': str(scan.value_column),
        'source_columns': str(scan.layout.columns),
        'value_column_note': scan.value_column_note,
        'importer': 'afv_data.daq.importer',
        # until the end is reached: what a killed import's recovered bag says
        COMPLETENESS_KEY: UNFINISHED,
        'samples_expected': str(plan.expected),
        'samples_written': '',
    }


def _write_bag(path: Path, bag: Path, custom: dict[str, str], scan: ascii_file.ScanResult,
               plan: _Plan, options: ImportOptions, scale: float, spill, size: int, bar,
               should_stop: Callable[[int], int | None],
               ) -> tuple[int, int | None, dict[str, str]]:
    """Pass 2 into the new bag, marked complete or interrupted; removed on any error.

    Returns (messages written, stop signal or None, the bag's custom data).
    """
    writer = BagWriter(bag, custom_data=custom, chunk_size_bytes=CHUNK_BYTES)
    try:
        published, stop = _write_messages(writer, scan, plan.conditioning, options, scale,
                                          plan.first_ns, plan.publish_rate, spill, size,
                                          bar.update, should_stop)
        if stop is None and published != plan.expected:   # pragma: no cover - bookkeeping
            raise DaqError(f'{path}: wrote {published} samples, expected {plan.expected} (did '
                           'the file change during the import?)')
        if stop is None:
            mark_complete(writer, published)
        else:
            mark_interrupted(writer, published, signal_name(stop))
        writer.close()
    except BaseException:
        writer.close()          # then remove this import's own half-written bag
        shutil.rmtree(bag, ignore_errors=True)
        raise
    return published, stop, writer.custom_data


def _condition_and_write(path: Path, bag: Path, options: ImportOptions,
                         should_stop: Callable[[int], int | None], bar, size: int,
                         scan: ascii_file.ScanResult, units: str, scale: float, spill,
                         ) -> ImportReport:
    """Everything after pass 1: the checks of the whole record, the bag, pass 2."""
    _check_rate(path, scan.sample_rate_hz, options)
    found = _record_warnings(path, scan, options)
    plan = _plan(path, scan, options, scale)
    for warning in found:
        warnings.warn(warning, stacklevel=4)     # at the caller of import_recording
    custom = _custom_data(path, size, scan, options, units, plan, found)
    stop = should_stop(0)
    if stop:
        raise ImportInterrupted(path, stop)
    published, stop, custom = _write_bag(path, bag, custom, scan, plan, options, scale, spill,
                                         size, bar, should_stop)
    report = ImportReport(str(path), str(bag), options.topic, scan.layout.header_lines,
                          scan.blank_lines, scan.sample_count, scan.sample_rate_hz,
                          scan.duration_s, published, plan.publish_rate, plan.offset,
                          plan.start_ns, [str(w) for w in found], custom, plan.expected,
                          COMPLETE if stop is None else INTERRUPTED,
                          None if stop is None else signal_name(stop), scan.time_column,
                          scan.time_column_note, scan.layout.columns, scan.value_column,
                          scan.value_column_note)
    if stop is not None:
        raise ImportInterrupted(path, stop, report)
    return report


def _spilled(spill, count: int, step: int) -> Iterator[np.ndarray]:
    """The ``count`` float64 values of pass 1 read back from ``spill``, ``step`` at a time."""
    spill.flush()
    spill.seek(0)
    while count > 0:
        n = min(step, count)
        block = np.frombuffer(spill.read(8 * n), dtype=np.float64)
        if len(block) != n:     # pragma: no cover - the file is this process's own
            raise DaqError(f'temporary file of the import: {len(block)} values, expected {n}')
        yield block
        count -= n


def _write_messages(writer: BagWriter, scan: ascii_file.ScanResult, conditioning: Conditioning,
                    options: ImportOptions, scale: float, first_ns: int, publish_rate: float,
                    spill, size: int, on_bytes: Callable[[int], None],
                    should_stop: Callable[[int], int | None]) -> tuple[int, int | None]:
    """Pass 2: condition and write; returns (messages written, stop signal or None)."""
    writer.add_topic(options.topic, IMU_TYPE)
    step = options.block_samples
    count = scan.sample_count

    def values() -> Iterator[np.ndarray]:
        for block in _spilled(spill, count, step):
            on_bytes(size * len(block) / count)         # progress: file bytes' worth
            yield block * scale if scale != 1.0 else block

    records = ImuRecords(options.frame_id)
    published = 0
    for block in condition_blocks(values(), conditioning, step=step,
                                  workers=CONDITION_WORKERS):
        for start in range(0, len(block), WRITE_BATCH):
            part = block[start:start + WRITE_BATCH]
            # the stop is asked for before each message, as if they were written one by one
            stop, n = None, len(part)
            for i in range(n):
                stop = should_stop(published + i)
                if stop:
                    n = i
                    break
            # stamps as round(k * 1e9 / rate) (np.rint rounds half to even, as round does)
            stamps = first_ns + np.rint(np.arange(published, published + n) * 1e9
                                        / publish_rate).astype(np.int64)
            if n:
                writer.write_block(options.topic, stamps, records.block(stamps, part[:n]),
                                   records.size)
            published += n
            if stop:
                return published, stop
    return published, None
