"""Topic and service names and their QoS: the graph's contract, in one place.

docs/ARCHITECTURE.md lists the same table with message types, units and frames;
keep the two in step.

QoS choices:

* ``SIMULATION_CHAIN`` (RELIABLE, KEEP_LAST 5000, VOLATILE) for every topic of the
  simulation chain (wheel inputs -> dynamics -> recorder, DAQ replay). A lost sample
  would make a run irreproducible, so these must not be best effort; the deep
  history absorbs bursts of the as-fast-as-possible mode.
* ``STATUS`` (RELIABLE, KEEP_LAST 10) for low-rate status (comfort figures,
  diagnostics, progress).
* ``LATCHED`` (RELIABLE, KEEP_LAST 1, TRANSIENT_LOCAL) for "latest value" topics
  that late joiners must still get (optimiser result, run metadata).
* ``CLOCK`` follows rclpy's own /clock subscription (BEST_EFFORT is what the
  TimeSource subscribes with; a RELIABLE publisher matches it).
"""
from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

# Re-exported: the names live without rclpy.
from afv_dynamics.names import (
    BODY_ACCELERATIONS,
    CLOCK,
    COMFORT,
    DAQ_IMU,
    DAQ_STATUS,
    DYNAMICS_DIAGNOSTICS,
    FRAME_CHASSIS,
    FRAME_HEAD,
    FRAME_SEAT,
    HEAD_IMU,
    SEAT_IMU,
    SEAT_OPTIMISE,
    SEAT_OPTIMISER_CANCEL,
    SEAT_OPTIMISER_GET_RESULT,
    SEAT_OPTIMISER_PROGRESS,
    SEAT_PARAMETERS,
    STATE,
    TERRAIN_STATUS,
    WHEEL_INPUTS,
    WHEEL_NAMES,
)

# --- QoS ------------------------------------------------------------------
SIMULATION_CHAIN = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=5000,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
STATUS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=10,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
LATCHED = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
CLOCK_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=10,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)

__all__ = [
    'WHEEL_INPUTS', 'TERRAIN_STATUS', 'SEAT_IMU', 'HEAD_IMU', 'BODY_ACCELERATIONS', 'STATE',
    'COMFORT', 'DYNAMICS_DIAGNOSTICS', 'DAQ_IMU', 'DAQ_STATUS', 'SEAT_PARAMETERS', 'CLOCK',
    'SEAT_OPTIMISE', 'WHEEL_NAMES', 'FRAME_CHASSIS', 'FRAME_SEAT', 'FRAME_HEAD',
    'SEAT_OPTIMISER_PROGRESS', 'SEAT_OPTIMISER_CANCEL', 'SEAT_OPTIMISER_GET_RESULT',
    'SIMULATION_CHAIN', 'STATUS', 'LATCHED', 'CLOCK_QOS']
