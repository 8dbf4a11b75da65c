"""Comparison of two acceleration signals (simulation vs DAQ, run A vs run B; no rclpy).

* :func:`compare_sources` / :func:`compare_signals` -> :class:`ComparisonResult` (``to_dict``).
* :func:`load_signal` reads a bag (sensor_msgs/Imu ``linear_acceleration.z``, header stamps)
  or a text file (CSV ``time,accel`` or the ASCII recording format).
* :func:`shared_clock`: stamps are one clock only when the sources say so (one bag or file,
  one graph run); otherwise the first samples are lined up and the content aligns.
* :func:`estimate_lag` (cross-correlation of the whole records, parabolic sub-sample peak,
  peak correlation and ratio to the next-best peak), :func:`save_comparison_png`.
* The figures of each signal are :class:`afv_dynamics.comfort.SignalFigures`.
"""
from afv_data.compare.alignment import (
    MIN_PEAK_CORRELATION,
    MIN_PEAK_RATIO,
    LagEstimate,
    estimate_lag,
    parabolic_offset,
)
from afv_data.compare.comparison import (
    MAX_ACCELERATION_M_S2,
    STAMP_MODES,
    compare_signals,
    compare_sources,
    shared_clock,
)
from afv_data.compare.errors import CompareError, SignalSourceError
from afv_data.compare.plot import save_comparison_png
from afv_data.compare.result import ComparisonResult, PowerSpectra, SignalSummary
from afv_data.compare.sensor import apply_highpass
from afv_data.compare.sources import (
    DAQ_SEAT_TOPIC,
    RUN_ID_KEY,
    SIMULATION_SEAT_TOPIC,
    AccelerationSignal,
    bag_clock,
    is_bag,
    load_signal,
    pick_imu_topic,
    read_bag_signal,
    read_text_signal,
)

__all__ = [
    'DAQ_SEAT_TOPIC', 'MAX_ACCELERATION_M_S2', 'MIN_PEAK_CORRELATION', 'MIN_PEAK_RATIO',
    'RUN_ID_KEY', 'SIMULATION_SEAT_TOPIC', 'STAMP_MODES', 'AccelerationSignal', 'CompareError',
    'ComparisonResult', 'LagEstimate', 'PowerSpectra', 'SignalSourceError',
    'SignalSummary', 'apply_highpass', 'bag_clock', 'compare_signals', 'compare_sources',
    'estimate_lag', 'is_bag', 'load_signal', 'parabolic_offset', 'pick_imu_topic',
    'read_bag_signal', 'read_text_signal', 'save_comparison_png', 'shared_clock',
]
