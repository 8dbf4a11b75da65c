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

from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile,
                       ReliabilityPolicy)

# --- topics ---------------------------------------------------------------
WHEEL_INPUTS = '/terrain/wheel_inputs'       # sensor_msgs/JointState, wheel_1..wheel_7
TERRAIN_STATUS = '/terrain/status'           # diagnostic_msgs/DiagnosticArray
SEAT_IMU = '/dynamics/seat/imu'              # sensor_msgs/Imu, seat (Yp) acceleration
HEAD_IMU = '/dynamics/head/imu'              # sensor_msgs/Imu, head (Yh) acceleration
BODY_ACCELERATIONS = '/dynamics/body_accelerations'  # sensor_msgs/JointState (see ARCHITECTURE)
STATE = '/dynamics/state'                    # sensor_msgs/JointState, 14 dof pos/vel
COMFORT = '/dynamics/comfort'                # diagnostic_msgs/DiagnosticArray
DYNAMICS_DIAGNOSTICS = '/diagnostics'        # diagnostic_msgs/DiagnosticArray
DAQ_IMU = '/daq/seat/imu'                    # sensor_msgs/Imu, measured seat acceleration
DAQ_STATUS = '/daq/status'                   # diagnostic_msgs/DiagnosticArray
SEAT_PARAMETERS = '/seat_optimiser/result'   # std_msgs/String (JSON), latched
CLOCK = '/clock'                             # rosgraph_msgs/Clock

# --- services -------------------------------------------------------------
SEAT_OPTIMISE = '/seat_optimiser/optimise'   # see afv_seat_opt.nodes.seat_optimiser_node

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

WHEEL_NAMES = tuple(f'wheel_{i}' for i in range(1, 8))
FRAME_CHASSIS = 'base_link'      # chassis frame at the c.g., x forward, z up (REP 103)
FRAME_SEAT = 'crew_seat'         # seat frame, z up
FRAME_HEAD = 'crew_head'
