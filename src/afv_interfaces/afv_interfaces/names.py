"""The graph's names: one table of topics, one of services, the node names, wheels and frames.

Pure Python (no rclpy): core modules, bag readers and docs tests import it. The QoS profile
of each ``qos`` key is in :mod:`afv_interfaces.qos`. docs/ARCHITECTURE.md's topic table is
checked against :data:`TOPICS` by a test (both ways).

Names are relative (no leading '/'), so a graph runs under a namespace
(``--ros-args -r __ns:=/vehicle_2``: the terrain publishes ``/vehicle_2/terrain/wheel_inputs``);
in the default namespace they resolve to ``/terrain/wheel_inputs`` etc. Only ``/clock`` and
``/diagnostics`` are global, by ROS convention (as ``/rosout`` and ``/parameter_events``). A
bag records resolved (absolute) names: :func:`absolute` gives them.
"""
from __future__ import annotations

from dataclasses import dataclass

# --- nodes (no ``_node`` suffix; the executables keep theirs) ------------------------------
NODE_TERRAIN = 'terrain'
NODE_DYNAMICS = 'dynamics'
NODE_RECORDER = 'recorder'
NODE_DAQ_REPLAY = 'daq_replay'
NODE_SEAT_OPTIMISER = 'seat_optimiser'
NODE_LIVE_VIEW = 'live_view'
NODE_NAMES = (NODE_TERRAIN, NODE_DYNAMICS, NODE_RECORDER, NODE_DAQ_REPLAY, NODE_SEAT_OPTIMISER,
              NODE_LIVE_VIEW)

# --- wheels and frames (REP 103) -----------------------------------------------------------
WHEEL_NAMES = tuple(f'wheel_{i}' for i in range(1, 8))
FRAME_CHASSIS = 'base_link'      # chassis frame at the c.g., x forward, z up (REP 103)
FRAME_SEAT = 'crew_seat'         # seat frame, z up
FRAME_HEAD = 'crew_head'

#: The QoS keys of :class:`TopicSpec` (profiles: afv_interfaces.qos).
QOS_KEYS = ('simulation_chain', 'status', 'latched', 'clock', 'run_status', 'acknowledgement')

#: The terrain's run status messages (terrain/status), written by the terrain and parsed by
#: the dynamics node and the recorder: a run starts, a run has published its last sample.
RUN_STARTED = 'started'
RUN_DONE = 'done'


def wheel_names(count: int) -> list[str]:
    """wheel_1..wheel_<count> (the vehicle's seven: :data:`WHEEL_NAMES`)."""
    return list(WHEEL_NAMES) if count == len(WHEEL_NAMES) else [
        f'wheel_{i}' for i in range(1, count + 1)]


def absolute(name: str, namespace: str = '/') -> str:
    """The resolved name of a relative ``name`` in ``namespace`` (a global name unchanged):
    what a node of that namespace publishes on, and what a bag records.
    """
    if name.startswith('/'):
        return name
    namespace = '/' + namespace.strip('/')
    return f'{namespace.rstrip("/")}/{name}'


@dataclass(frozen=True)
class TopicSpec:
    """One topic of the graph: what it carries, in which units and frame, and who sends it."""

    name: str                       # relative ('terrain/wheel_inputs'), or global ('/clock')
    type: str                       # 'sensor_msgs/msg/JointState'
    qos: str                        # a key of QOS_KEYS
    units: str
    frame: str                      # header.frame_id, '' when the message has none
    publishers: tuple[str, ...]     # node names (NODE_NAMES)
    description: str

    def __post_init__(self) -> None:
        if self.qos not in QOS_KEYS:
            raise ValueError(f'{self.name}: qos: expected one of {", ".join(QOS_KEYS)}, '
                             f'got {self.qos!r}')
        unknown = set(self.publishers) - set(NODE_NAMES)
        if unknown:
            raise ValueError(f'{self.name}: publishers: unknown node(s) {sorted(unknown)}')

    @property
    def absolute(self) -> str:
        """The name in the default namespace ('/terrain/wheel_inputs')."""
        return absolute(self.name)


@dataclass(frozen=True)
class ServiceSpec:
    """One service of the graph."""

    name: str                       # relative ('dynamics/reset')
    type: str                       # 'std_srvs/srv/Trigger'
    server: str                     # node name
    description: str

    @property
    def absolute(self) -> str:
        return absolute(self.name)


_IMU = 'sensor_msgs/msg/Imu'
_JOINT_STATE = 'sensor_msgs/msg/JointState'
_DIAGNOSTICS = 'diagnostic_msgs/msg/DiagnosticArray'

#: The graph's topics, in the order of docs/ARCHITECTURE.md's table.
TOPICS: tuple[TopicSpec, ...] = (
    TopicSpec('terrain/wheel_inputs', _JOINT_STATE, 'simulation_chain', 'm, m/s', FRAME_CHASSIS,
              (NODE_TERRAIN,), 'road displacement (position) and vertical velocity (velocity) '
              'under wheel_1..wheel_7, one message per sample'),
    TopicSpec('terrain/status', _DIAGNOSTICS, 'run_status', 's, m/s, km/h', FRAME_CHASSIS,
              (NODE_TERRAIN,), "'started' (announced samples, mode, wheel lags) and 'done'; "
              'latched: a late joiner gets the current run status'),
    TopicSpec('terrain/wheel_inputs/acknowledged', 'std_msgs/msg/Header', 'acknowledgement', 's',
              '', (NODE_DYNAMICS, NODE_RECORDER),
              "a consumer's progress: frame_id = its node's full name, stamp = the last wheel "
              'input it has processed (fast-mode flow control)'),
    TopicSpec('/clock', 'rosgraph_msgs/msg/Clock', 'clock', 's', '',
              (NODE_TERRAIN, NODE_DAQ_REPLAY), 'simulation time (fast mode), never both'),
    TopicSpec('dynamics/seat/imu', _IMU, 'simulation_chain', 'm/s^2', FRAME_SEAT,
              (NODE_DYNAMICS,), 'seat (Yp) vertical acceleration without g, every sample'),
    TopicSpec('dynamics/head/imu', _IMU, 'simulation_chain', 'm/s^2', FRAME_HEAD,
              (NODE_DYNAMICS,), 'head (Yh) vertical acceleration without g, every sample'),
    TopicSpec('dynamics/body_accelerations', _JOINT_STATE, 'simulation_chain',
              'm, rad, m/s, rad/s, m/s^2, rad/s^2', FRAME_CHASSIS, (NODE_DYNAMICS,),
              'body dofs: position, velocity, effort = acceleration'),
    TopicSpec('dynamics/state', _JOINT_STATE, 'simulation_chain', 'm, rad, m/s, rad/s',
              FRAME_CHASSIS, (NODE_DYNAMICS,), 'all 14 dof: position and velocity'),
    TopicSpec('dynamics/comfort', _DIAGNOSTICS, 'status', 'm/s^2, m/s^1.75, s', '',
              (NODE_DYNAMICS,), 'ISO 2631-1 figures of the run so far, and at its end'),
    TopicSpec('/diagnostics', _DIAGNOSTICS, 'status', 's', '', (NODE_DYNAMICS, NODE_RECORDER),
              'input stream, real-time lag (dynamics); messages per topic (recorder)'),
    TopicSpec('daq/seat/imu', _IMU, 'simulation_chain', 'm/s^2', FRAME_SEAT, (NODE_DAQ_REPLAY,),
              "the recording's seat acceleration"),
    TopicSpec('daq/status', _DIAGNOSTICS, 'status', '', '', (NODE_DAQ_REPLAY,),
              'replay progress, end of file, errors'),
    TopicSpec('seat_optimiser/progress', _DIAGNOSTICS, 'status', 's', '',
              (NODE_SEAT_OPTIMISER,), 'a running optimisation, 4 Hz and at its end'),
    TopicSpec('seat_optimiser/result', 'std_msgs/msg/String', 'latched', 'SI (JSON)', '',
              (NODE_SEAT_OPTIMISER,), 'the latest optimisation result, JSON'),
)

#: The graph's services.
SERVICES: tuple[ServiceSpec, ...] = (
    ServiceSpec('dynamics/reset', 'std_srvs/srv/Trigger', NODE_DYNAMICS,
                'end the run; pending model parameters apply'),
    ServiceSpec('seat_optimiser/optimise', 'std_srvs/srv/Trigger', NODE_SEAT_OPTIMISER,
                "start an optimisation with the request in the node's parameters"),
    ServiceSpec('seat_optimiser/cancel', 'std_srvs/srv/Trigger', NODE_SEAT_OPTIMISER,
                'stop the running optimisation'),
    ServiceSpec('seat_optimiser/get_result', 'std_srvs/srv/Trigger', NODE_SEAT_OPTIMISER,
                'the latest result JSON'),
)

TOPIC_SPECS: dict[str, TopicSpec] = {spec.name: spec for spec in TOPICS}
SERVICE_SPECS: dict[str, ServiceSpec] = {spec.name: spec for spec in SERVICES}


def topic(name: str) -> TopicSpec:
    """The spec of a topic by its name in the table (relative), or its absolute name in the
    default namespace; KeyError naming the known topics otherwise.
    """
    spec = TOPIC_SPECS.get(name) or TOPIC_SPECS.get(name.removeprefix('/'))
    if spec is None:
        raise KeyError(f'{name}: not a topic of the graph; expected one of '
                       f'{", ".join(TOPIC_SPECS)}')
    return spec


# --- readable constants, from the tables ---------------------------------------------------
WHEEL_INPUTS = TOPIC_SPECS['terrain/wheel_inputs'].name
TERRAIN_STATUS = TOPIC_SPECS['terrain/status'].name
WHEEL_INPUTS_ACKNOWLEDGED = TOPIC_SPECS['terrain/wheel_inputs/acknowledged'].name
CLOCK = TOPIC_SPECS['/clock'].name
SEAT_IMU = TOPIC_SPECS['dynamics/seat/imu'].name
HEAD_IMU = TOPIC_SPECS['dynamics/head/imu'].name
BODY_ACCELERATIONS = TOPIC_SPECS['dynamics/body_accelerations'].name
STATE = TOPIC_SPECS['dynamics/state'].name
COMFORT = TOPIC_SPECS['dynamics/comfort'].name
DIAGNOSTICS = TOPIC_SPECS['/diagnostics'].name
DAQ_IMU = TOPIC_SPECS['daq/seat/imu'].name
DAQ_STATUS = TOPIC_SPECS['daq/status'].name
SEAT_OPTIMISER_PROGRESS = TOPIC_SPECS['seat_optimiser/progress'].name
SEAT_PARAMETERS = TOPIC_SPECS['seat_optimiser/result'].name

DYNAMICS_RESET = SERVICE_SPECS['dynamics/reset'].name
SEAT_OPTIMISE = SERVICE_SPECS['seat_optimiser/optimise'].name
SEAT_OPTIMISER_CANCEL = SERVICE_SPECS['seat_optimiser/cancel'].name
SEAT_OPTIMISER_GET_RESULT = SERVICE_SPECS['seat_optimiser/get_result'].name
