"""Import a seat-accelerometer ASCII recording into a rosbag2 MCAP bag (no rclpy).

Two passes over the file, both streaming in blocks (bounded memory for files of
hundreds of MB): pass 1 validates and finds the sample rate, the mean (offset)
and the clipping; pass 2 converts to m/s^2, removes the offset, low-passes
(zero-phase), resamples to the publication rate and writes ``sensor_msgs/Imu``
on ``/daq/seat/imu`` (vertical acceleration in ``linear_acceleration.z``,
orientation and angular velocity marked unknown with covariance[0] = -1, frame
``crew_seat``, header stamp = log time = recording start + sample time). The
recording's provenance and processing go into the bag's custom data.
"""
from __future__ import annotations

import json
import math
import sys
import warnings
from dataclasses import asdict, dataclass, field
from pathlib import Path

from afv_dynamics import names
from afv_ride.bags.messages import IMU_TYPE, imu_bytes
from afv_ride.bags.writer import BagWriter
from afv_ride.daq import ascii_file
from afv_ride.daq.conditioning import Conditioning, condition_blocks, output_length
from afv_ride.daq.errors import DaqError, DaqFileError, DaqWarning
from afv_ride.daq.units import normalise_units, scale_to_si

DAQ_IMU_TOPIC = names.DAQ_IMU
SEAT_FRAME = names.FRAME_SEAT

#: plausible sample rates of a seat-vibration DAQ (outside: error)
MIN_SAMPLE_RATE_HZ = 10.0
MAX_SAMPLE_RATE_HZ = 10e6


@dataclass
class ImportOptions:
    sample_rate_hz: float | None = None       # one-column files: required
    time_column: bool = False                 # column 0 is time [s]
    value_column: int | None = None           # 0-based acceleration column (default: last)
    units: str = 'm/s2'                       # 'm/s2', 'g' or 'V'
    sensitivity_mv_per_g: float | None = None # for units 'V'
    cutoff_hz: float = 100.0
    order: int = 4
    publish_rate_hz: float = 1000.0
    remove_offset: bool = True                # subtract the mean of the whole record
    sensor: str = ''
    location: str = 'crew seat (under the seat, stud mounted)'
    recording_start_ns: int | None = None     # default: the file's modification time
    jitter_tolerance: float = 0.01            # relative, for time-column files
    clip_run_length: int = 10
    topic: str = DAQ_IMU_TOPIC
    frame_id: str = SEAT_FRAME
    block_lines: int = ascii_file.DEFAULT_BLOCK_LINES
    block_samples: int = 1 << 18              # conditioning block (bounds the working memory)
    progress: bool | None = None              # None: when stderr is a TTY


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


def import_recording(source: str | Path, bag: str | Path,
                     options: ImportOptions | None = None) -> ImportReport:
    """Validate, condition and write ``source`` into the new bag ``bag``; see the module doc."""
    options = options or ImportOptions()
    path = Path(source)
    units = normalise_units(options.units)
    scale = scale_to_si(units, options.sensitivity_mv_per_g)
    if options.sample_rate_hz is not None:
        _check_rate(path, options.sample_rate_hz, options)
    if Path(bag).exists():
        raise DaqError(f'bag {bag} exists already; refusing to overwrite it')
    if not path.is_file():
        raise DaqFileError(path, None, 'file does not exist')

    size = path.stat().st_size
    progress = sys.stderr.isatty() if options.progress is None else options.progress
    from tqdm import tqdm
    with tqdm(total=2 * size, unit='B', unit_scale=True, desc=f'import {path.name}',
              file=sys.stderr, disable=not progress, leave=False) as bar:
        scan = ascii_file.scan_file(
            path, sample_rate_hz=options.sample_rate_hz, time_column=options.time_column,
            value_column=options.value_column, jitter_tolerance=options.jitter_tolerance,
            clip_run_length=options.clip_run_length, block_lines=options.block_lines,
            on_bytes=bar.update)
        _check_rate(path, scan.sample_rate_hz, options)
        found = list(scan.warnings)
        if options.publish_rate_hz > scan.sample_rate_hz:
            found.append(DaqWarning(path, None, f'publish rate {options.publish_rate_hz:g} Hz is '
                                    f'above the recording rate {scan.sample_rate_hz:g} Hz '
                                    '(upsampling adds no information)'))
        for warning in found:
            warnings.warn(warning, stacklevel=2)
        offset = scan.mean * scale if options.remove_offset else 0.0
        conditioning = Conditioning(scan.sample_rate_hz, options.cutoff_hz, options.order,
                                    options.publish_rate_hz, offset)
        up, down = conditioning.ratio
        publish_rate = scan.sample_rate_hz * up / down
        start_ns = (options.recording_start_ns if options.recording_start_ns is not None
                    else path.stat().st_mtime_ns)
        first_ns = start_ns + round(scan.first_time_s * 1e9)
        custom = {
            'source_file': str(path.resolve()),
            'source_size_bytes': str(size),
            'sensor': options.sensor,
            'location': options.location,
            'frame_id': options.frame_id,
            'topic': options.topic,
            'original_rate_hz': repr(scan.sample_rate_hz),
            'publish_rate_hz': repr(publish_rate),
            'resample': f'scipy.signal.resample_poly up={up} down={down}',
            'filter': (f'Butterworth low-pass, order {options.order}, cutoff {options.cutoff_hz:g}'
                       ' Hz, zero-phase (scipy.signal.sosfiltfilt)'),
            'cutoff_hz': repr(float(options.cutoff_hz)),
            'filter_order': str(options.order),
            'units': units,
            'sensitivity_mv_per_g': ('' if options.sensitivity_mv_per_g is None
                                     else repr(float(options.sensitivity_mv_per_g))),
            'published_units': 'm/s^2',
            'offset_removed_m_s2': repr(offset),
            'offset_method': 'mean of the whole record' if options.remove_offset else 'none',
            'header_lines': str(scan.layout.header_lines),
            'sample_count': str(scan.sample_count),
            'recording_start_ns': str(start_ns),
            'recording_start_source': ('given' if options.recording_start_ns is not None
                                       else 'file modification time'),
            'warnings': json.dumps([str(w) for w in found]),
            'importer': 'afv_ride.daq.importer',
        }
        published = 0
        expected = output_length(scan.sample_count, conditioning)
        with BagWriter(bag, custom_data=custom) as writer:
            writer.add_topic(options.topic, IMU_TYPE)
            values = (v * scale for v in ascii_file.iter_values(
                scan, time_column=options.time_column, value_column=options.value_column,
                block_lines=options.block_lines, on_bytes=bar.update))
            for block in condition_blocks(values, conditioning, step=options.block_samples):
                for z in block.tolist():
                    stamp = first_ns + round(published * 1e9 / publish_rate)
                    writer.write(options.topic, stamp, imu_bytes(stamp, z, options.frame_id))
                    published += 1
        if published != expected:   # pragma: no cover - guards the block bookkeeping
            raise DaqError(f'{path}: wrote {published} samples, expected {expected}')
    return ImportReport(str(path), str(bag), options.topic, scan.layout.header_lines,
                        scan.blank_lines, scan.sample_count, scan.sample_rate_hz,
                        scan.duration_s, published, publish_rate, offset, start_ns,
                        [str(w) for w in found], custom)
