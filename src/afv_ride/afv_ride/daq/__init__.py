"""Seat-accelerometer recordings: import, validation, conditioning (no rclpy).

* :mod:`.ascii_file` reads and validates ASCII/CSV files in blocks.
* :mod:`.units` converts g and volts (with a sensitivity in mV/g) to m/s^2.
* :mod:`.conditioning` removes the offset, low-passes (zero phase) and resamples.
* :mod:`.importer` writes the result as a rosbag2 MCAP bag (:mod:`.imu_records`: the
  messages of a block serialized at once).
* :mod:`.stopping` turns SIGINT/SIGTERM into a stop between two messages.
"""
from afv_ride.daq.conditioning import Conditioning, condition, condition_blocks
from afv_ride.daq.errors import DaqError, DaqFileError, DaqWarning, ImportInterrupted
from afv_ride.daq.importer import DAQ_IMU_TOPIC, ImportOptions, ImportReport, import_recording
from afv_ride.daq.stopping import StopSignals
from afv_ride.daq.units import STANDARD_GRAVITY, scale_to_si, to_si

__all__ = ['Conditioning', 'condition', 'condition_blocks', 'DaqError', 'DaqFileError',
           'DaqWarning', 'ImportInterrupted', 'DAQ_IMU_TOPIC', 'ImportOptions', 'ImportReport',
           'import_recording', 'StopSignals', 'STANDARD_GRAVITY', 'scale_to_si', 'to_si']
