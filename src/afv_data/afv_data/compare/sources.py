"""Acceleration series from a bag (sensor_msgs/Imu, linear_acceleration.z, header stamps)
or a text file (CSV ``time,accel``, or the ASCII recording format: header lines, then one
column of accelerations at a known rate or two columns time + acceleration).
"""
from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from afv_data.bags import bag_info, read_imu_series
from afv_data.compare.errors import SignalSourceError
from afv_interfaces import names

#: Seat Imu topics of the graph.
SIMULATION_SEAT_TOPIC = names.absolute(names.SEAT_IMU)   # as bags record it
DAQ_SEAT_TOPIC = names.absolute(names.DAQ_IMU)
IMU_TYPE = 'sensor_msgs/msg/Imu'

#: Header keys (lower case, spaces/dashes as underscores) read as the sample rate in Hz.
RATE_KEYS = ('sample_rate_hz', 'sample_rate', 'sampling_rate_hz', 'sampling_rate', 'rate_hz',
             'rate', 'fs', 'fs_hz')
#: Header keys read as the time of the first sample in s (one-column files).
START_KEYS = ('start_time_s', 'start_time', 't0_s', 't0')
#: Key of the bag's ``run_metadata`` JSON (custom data) that names its graph run: bags with
#: the same value were recorded in one run, so their stamps are one clock.
RUN_ID_KEY = 'run_id'

_META = re.compile(r'^[#%;/!\s]*([A-Za-z][A-Za-z0-9 _\-\[\]()/.]*?)\s*[:=]\s*(.+?)\s*$')
_NUMBER = re.compile(r'[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?')


@dataclass(frozen=True)
class AccelerationSignal:
    """A vertical acceleration series: ``time`` (s) and ``accel`` (m/s^2), equal lengths.

    ``clock`` names the clock of the stamps when the source knows it (two signals with the
    same ``clock`` have comparable stamps): 'the bag P' / 'the file P' for one recording,
    "graph run 'R'" for bags whose ``run_metadata`` carries ``run_id`` R; None: unknown.
    """

    time: np.ndarray
    accel: np.ndarray
    source: str = ''
    topic: str | None = None
    metadata: dict[str, str] = field(default_factory=dict)
    clock: str | None = None

    def __post_init__(self) -> None:
        time = np.asarray(self.time, dtype=float)
        accel = np.asarray(self.accel, dtype=float)
        name = self.source or 'signal'
        if time.ndim != 1 or accel.shape != time.shape or time.size < 2:
            raise SignalSourceError(f'{name}: expected 1-D time and acceleration of equal length '
                                    f'>= 2, got shapes {time.shape} and {accel.shape}')
        if not (np.all(np.isfinite(time)) and np.all(np.isfinite(accel))):
            raise SignalSourceError(f'{name}: time and acceleration must be finite numbers')
        if np.any(np.diff(time) <= 0.0):
            raise SignalSourceError(f'{name}: time stamps must increase strictly')
        object.__setattr__(self, 'time', time)
        object.__setattr__(self, 'accel', accel)

    @property
    def sample_rate(self) -> float:
        """Mean sample rate in Hz, (N - 1) / (t_last - t_first)."""
        return (self.time.size - 1) / (self.time[-1] - self.time[0])

    @property
    def label(self) -> str:
        return f'{self.source} {self.topic}' if self.topic else self.source


def is_bag(path: str | Path) -> bool:
    """A rosbag2 directory (metadata.yaml or .mcap/.db3 inside) or an .mcap/.db3 file."""
    path = Path(path)
    if path.is_dir():
        return (path / 'metadata.yaml').exists() or any(path.glob('*.mcap')) or any(
            path.glob('*.db3'))
    return path.suffix in ('.mcap', '.db3')


def pick_imu_topic(bag: str | Path) -> str:
    """The seat Imu topic of ``bag``: the only Imu topic, else the graph's seat topic."""
    topics = bag_info(bag).topics
    imu = sorted(t for t, s in topics.items() if s.msgtype == IMU_TYPE)
    if len(imu) == 1:
        return imu[0]
    known = [t for t in (DAQ_SEAT_TOPIC, SIMULATION_SEAT_TOPIC) if t in imu]
    if len(known) == 1:
        return known[0]
    raise SignalSourceError(
        f'bag {bag}: cannot choose the seat Imu topic among '
        f'{", ".join(imu) or "no sensor_msgs/msg/Imu topics"}; give it with --topic-a/--topic-b')


def bag_clock(bag: str | Path, custom_data: dict[str, str]) -> str:
    """The clock of a bag's stamps (see :attr:`AccelerationSignal.clock`): its graph run
    when ``run_metadata`` names one, else the bag itself. A DAQ import's recording start
    (by default the file's modification time) names no clock.
    """
    try:
        run = json.loads(custom_data.get('run_metadata') or '{}')
    except ValueError:
        run = {}
    run_id = run.get(RUN_ID_KEY) if isinstance(run, dict) else None
    if isinstance(run_id, (str, int)) and not isinstance(run_id, bool) and str(run_id).strip():
        return f'graph run {str(run_id)!r} (run_metadata {RUN_ID_KEY})'
    return f'the bag {Path(bag).resolve()}'


def read_bag_signal(bag: str | Path, topic: str | None = None) -> AccelerationSignal:
    """``linear_acceleration.z`` of ``topic`` (default: :func:`pick_imu_topic`), header stamps."""
    topic = topic or pick_imu_topic(bag)
    time, accel = read_imu_series(bag, topic)
    if time.size < 2:
        raise SignalSourceError(f'bag {bag}: topic {topic} holds {time.size} messages; '
                                'expected >= 2')
    order = np.argsort(time, kind='stable')
    time, accel = time[order], accel[order]
    if np.any(np.diff(time) <= 0.0):
        raise SignalSourceError(f'bag {bag}: topic {topic} has repeated header stamps; '
                                'expected one message per sample time')
    custom = dict(bag_info(bag).custom_data)
    return AccelerationSignal(time, accel, source=str(bag), topic=topic, metadata=custom,
                              clock=bag_clock(bag, custom))


def _header_key(text: str) -> str:
    return re.sub(r'[\s\-]+', '_', re.sub(r'[\[\]()]', '', text.strip().lower()))


def _split(line: str) -> list[str]:
    return [p for p in re.split(r'[,;\t ]+', line.strip()) if p]


def _is_data(line: str) -> bool:
    parts = _split(line)
    return bool(parts) and all(_NUMBER.fullmatch(p) for p in parts)


def _first_number(text: str) -> float | None:
    match = _NUMBER.search(text)
    return float(match.group(0)) if match else None


def _read_header(path: Path) -> tuple[dict[str, str], int, str]:
    """``(metadata of the key: value header lines, header line count, first data line)``."""
    metadata: dict[str, str] = {}
    skip = 0
    try:
        with path.open('r', encoding='utf8', errors='replace') as handle:
            for line in handle:
                if _is_data(line):
                    return metadata, skip, line
                skip += 1
                match = _META.match(line)
                if match:
                    metadata[_header_key(match.group(1))] = match.group(2)
    except OSError as exc:
        raise SignalSourceError(f'{path}: cannot read the recording: {exc}') from None
    raise SignalSourceError(f'{path}: no rows of numbers found; expected header lines then '
                            'one column (acceleration) or two (time, acceleration)')


def _header_rate(metadata: dict[str, str]) -> float | None:
    """The number of the first :data:`RATE_KEYS` entry of the header, if any."""
    for key in RATE_KEYS:
        if key in metadata:
            return _first_number(metadata[key])
    return None


def _header_start(metadata: dict[str, str]) -> float:
    """The first :data:`START_KEYS` entry of the header that holds a number, else 0."""
    for key in START_KEYS:
        if key in metadata and _first_number(metadata[key]) is not None:
            return float(_first_number(metadata[key]))
    return 0.0


def read_text_signal(path: str | Path, sample_rate: float | None = None) -> AccelerationSignal:
    """A text recording: header lines (any non-numeric line; ``key: value`` ones are kept as
    metadata), then rows of numbers separated by commas, semicolons, tabs or spaces.

    Two or more columns: time (s), acceleration (m/s^2). One column: accelerations at
    ``sample_rate`` Hz (default: the header's ``sample_rate_hz``/``fs``/... entry), the first
    at the header's ``start_time_s`` (default 0).
    """
    path = Path(path)
    metadata, skip, first = _read_header(path)
    delimiter = ',' if ',' in first else (';' if ';' in first else None)
    try:
        data = np.loadtxt(path, skiprows=skip, delimiter=delimiter, ndmin=2, comments='#')
    except ValueError as exc:
        raise SignalSourceError(f'{path}: rows after line {skip} are not all numbers: '
                                f'{exc}') from None
    if data.shape[0] < 2:
        raise SignalSourceError(f'{path}: {data.shape[0]} samples; expected >= 2')
    clock = f'the file {path.resolve()}'
    if data.shape[1] >= 2:
        return AccelerationSignal(data[:, 0], data[:, 1], source=str(path), metadata=metadata,
                                  clock=clock)
    if sample_rate is None:
        sample_rate = _header_rate(metadata)
    if sample_rate is None or not math.isfinite(sample_rate) or sample_rate <= 0.0:
        raise SignalSourceError(f'{path}: one column of accelerations and no sample rate; expected '
                                'a header line such as "sample_rate_hz: 100000" or '
                                '--text-rate-hz HZ')
    time = _header_start(metadata) + np.arange(data.shape[0]) / float(sample_rate)
    return AccelerationSignal(time, data[:, 0], source=str(path), metadata=metadata,
                              clock=clock)


def load_signal(path: str | Path, topic: str | None = None,
                sample_rate: float | None = None) -> AccelerationSignal:
    """A bag (see :func:`read_bag_signal`) or a text file (see :func:`read_text_signal`)."""
    path = Path(path)
    if not path.exists():
        raise SignalSourceError(f'{path} does not exist; expected a bag or a text recording')
    if is_bag(path):
        return read_bag_signal(path, topic)
    if topic is not None:
        raise SignalSourceError(f'{path} is a text file, not a bag: a topic ({topic}) '
                                'does not apply')
    return read_text_signal(path, sample_rate)
