"""Comparison of two acceleration signals (simulation vs DAQ, run A vs run B; no rclpy).

* :func:`compare_sources` / :func:`compare_signals` -> :class:`ComparisonResult` (``to_dict``).
* :func:`load_signal` reads a bag (sensor_msgs/Imu ``linear_acceleration.z``, header stamps)
  or a text file (CSV ``time,accel`` or the ASCII recording format).
* :func:`shared_clock`: stamps are one clock only when the sources say so (one bag or file,
  one graph run); otherwise the first samples are lined up and the content aligns.
* :func:`estimate_lag` (cross-correlation of the whole records, parabolic sub-sample peak,
  peak correlation and ratio to the next-best peak), :func:`save_comparison_png`.
* The figures of each signal are :class:`afv_dynamics.comfort.SignalFigures`.

The names load their module on first use (PEP 562, :mod:`afv_interfaces.lazy`): the
CLI's parser reads the comparison's defaults (``options``) without the bag reader or scipy.
"""
from afv_interfaces.lazy import lazy_exports

__all__, __getattr__, __dir__ = lazy_exports(__name__, {
    '.alignment': ('MIN_PEAK_CORRELATION', 'MIN_PEAK_RATIO', 'LagEstimate', 'estimate_lag',
                   'parabolic_offset'),
    '.comparison': ('MAX_ACCELERATION_M_S2', 'compare_signals', 'compare_sources', 'shared_clock'),
    '.options': ('STAMP_MODES',),
    '.errors': ('CompareError', 'SignalSourceError'),
    '.plot': ('save_comparison_png',),
    '.result': ('ComparisonResult', 'PowerSpectra', 'SignalSummary'),
    '.sensor': ('apply_highpass',),
    '.sources': ('DAQ_SEAT_TOPIC', 'RUN_ID_KEY', 'SIMULATION_SEAT_TOPIC', 'AccelerationSignal',
                 'bag_clock', 'is_bag', 'load_signal', 'pick_imu_topic', 'read_bag_signal',
                 'read_text_signal'),
})
