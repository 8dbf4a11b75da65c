"""Seat-accelerometer recordings: import, validation, conditioning (no rclpy).

* :mod:`.options` holds the import's options and their defaults (light: the CLI reads it).
* :mod:`.ascii_file` reads and validates ASCII/CSV files in blocks.
* :mod:`.units` converts g and volts (with a sensitivity in mV/g) to m/s^2.
* :mod:`.conditioning` removes the offset, low-passes (zero phase) and resamples.
* :mod:`.importer` writes the result as a rosbag2 MCAP bag (:mod:`.imu_records`: the
  messages of a block serialized at once).

The names below load their module on first use (PEP 562, :mod:`afv_interfaces.lazy`):
importing a light submodule (``afv_data.daq.options``, ``.replay_schedule``) does not pay
for scipy and pyarrow.
"""
from afv_interfaces.lazy import lazy_exports

__all__, __getattr__, __dir__ = lazy_exports(__name__, {
    '.conditioning': ('Conditioning', 'condition', 'condition_blocks'),
    '.errors': ('DaqError', 'DaqFileError', 'DaqWarning', 'ImportInterrupted'),
    '.options': ('DAQ_IMU_TOPIC', 'ImportOptions'),
    '.importer': ('ImportReport', 'import_recording'),
    '.units': ('STANDARD_GRAVITY', 'scale_to_si'),
})
