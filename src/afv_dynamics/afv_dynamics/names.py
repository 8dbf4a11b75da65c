"""Topic, service and frame names of the graph (no rclpy: core modules may import this).

:mod:`afv_dynamics.topics` re-exports these together with the QoS profiles.
"""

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
SEAT_OPTIMISER_PROGRESS = '/seat_optimiser/progress'  # diagnostic_msgs/DiagnosticArray, STATUS
CLOCK = '/clock'                             # rosgraph_msgs/Clock

# --- services -------------------------------------------------------------
SEAT_OPTIMISE = '/seat_optimiser/optimise'   # see afv_seat_opt.nodes.seat_optimiser_node
SEAT_OPTIMISER_CANCEL = '/seat_optimiser/cancel'          # std_srvs/Trigger
SEAT_OPTIMISER_GET_RESULT = '/seat_optimiser/get_result'  # std_srvs/Trigger

WHEEL_NAMES = tuple(f'wheel_{i}' for i in range(1, 8))
FRAME_CHASSIS = 'base_link'      # chassis frame at the c.g., x forward, z up (REP 103)
FRAME_SEAT = 'crew_seat'         # seat frame, z up
FRAME_HEAD = 'crew_head'
