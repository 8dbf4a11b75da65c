"""The options of a DAQ import: the one source of their defaults (no numpy, no scipy).

``afv-ride daq import`` builds its options from these field defaults and
:class:`afv_data.daq.conditioning.Conditioning` takes its cut-off, order and publication
rate from them, so a default is written here only. Kept free of heavy imports: the CLI
reads it to build its parser.
"""
from __future__ import annotations

from dataclasses import dataclass

from afv_interfaces import names

DAQ_IMU_TOPIC = names.absolute(names.DAQ_IMU)   # as bags record it
SEAT_FRAME = names.FRAME_SEAT
#: units an import reads (afv_data.daq.units converts them to m/s^2)
UNITS = ('m/s2', 'g', 'V')
#: text lines read per block by :mod:`afv_data.daq.ascii_file`
DEFAULT_BLOCK_LINES = 100_000


@dataclass
class ImportOptions:
    sample_rate_hz: float | None = None       # one-column files: required
    time_column: bool | None = None           # column 0 is time [s]; None: detect it
    value_column: int | None = None           # 0-based acceleration column (default: last)
    units: str = UNITS[0]                     # one of UNITS
    sensitivity_mv_per_g: float | None = None # for units 'V'
    full_scale: float | None = None           # declared sensor range, file units: beyond = error
    cutoff_hz: float = 100.0                  # zero-phase Butterworth low-pass (paper: 100 Hz)
    order: int = 4                            # Butterworth order
    publish_rate_hz: float = 1000.0           # rate of the Imu messages in the bag
    remove_offset: bool = True                # subtract the mean of the whole record
    sensor: str = ''
    location: str = 'crew seat (under the seat, stud mounted)'
    recording_start_ns: int | None = None     # default: the file's modification time
    jitter_tolerance: float = 0.01            # relative, for time-column files
    clip_run_length: int = 10
    topic: str = DAQ_IMU_TOPIC
    frame_id: str = SEAT_FRAME
    block_lines: int = DEFAULT_BLOCK_LINES
    block_samples: int = 1 << 18              # conditioning block (bounds the working memory)
    progress: bool | None = None              # None: when stderr is a TTY
