"""Seat-accelerometer recordings: import, validation, conditioning (no rclpy).

* :mod:`.options` holds the import's options and their defaults (light: the CLI reads it).
* :mod:`.ascii_file` reads and validates ASCII/CSV files in blocks.
* :mod:`.units` converts g and volts (with a sensitivity in mV/g) to m/s^2.
* :mod:`.conditioning` removes the offset, low-passes (zero phase) and resamples.
* :mod:`.importer` writes the result as a rosbag2 MCAP bag (:mod:`.imu_records`: the
  messages of a block serialized at once).
* :mod:`.stopping` turns SIGINT/SIGTERM into a stop between two messages.

The names below load their module on first use (PEP 562): importing a light submodule
(``afv_data.daq.options``, ``.replay_schedule``) does not pay for scipy and pyarrow.
"""
from __future__ import annotations

import importlib
from typing import Any

_WHERE = {
    'Conditioning': 'conditioning', 'condition': 'conditioning',
    'condition_blocks': 'conditioning',
    'DaqError': 'errors', 'DaqFileError': 'errors', 'DaqWarning': 'errors',
    'ImportInterrupted': 'errors',
    'DAQ_IMU_TOPIC': 'options', 'ImportOptions': 'options',
    'ImportReport': 'importer', 'import_recording': 'importer',
    'StopSignals': 'stopping',
    'STANDARD_GRAVITY': 'units', 'scale_to_si': 'units',
}

__all__ = list(_WHERE)


def __getattr__(name: str) -> Any:
    module = _WHERE.get(name)
    if module is None:
        raise AttributeError(f'module {__name__!r} has no attribute {name!r}')
    value = getattr(importlib.import_module(f'{__name__}.{module}'), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
