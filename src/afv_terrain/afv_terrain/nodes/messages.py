"""numpy rows -> ROS messages for the terrain node."""
from __future__ import annotations

from collections.abc import Mapping, Sequence

from builtin_interfaces.msg import Time as TimeMsg
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from sensor_msgs.msg import JointState

from afv_dynamics import topics

STATUS_NAME = 'terrain_node'


def stamp(nanoseconds: int) -> TimeMsg:
    """builtin_interfaces/Time from integer nanoseconds."""
    seconds, remainder = divmod(int(nanoseconds), 1_000_000_000)
    return TimeMsg(sec=seconds, nanosec=remainder)


def wheel_names(count: int) -> list[str]:
    return list(topics.WHEEL_NAMES) if count == len(topics.WHEEL_NAMES) else [
        f'wheel_{i}' for i in range(1, count + 1)]


def wheel_input_message(stamp_ns: int, names: Sequence[str], displacement: Sequence[float],
                        velocity: Sequence[float]) -> JointState:
    """One sample: position = road displacement a_i (m), velocity = da_i/dt (m/s), no effort."""
    message = JointState(name=list(names), position=list(displacement), velocity=list(velocity))
    message.header.stamp = stamp(stamp_ns)
    message.header.frame_id = topics.FRAME_CHASSIS
    return message


def status_message(stamp_ns: int, message: str, values: Mapping[str, str],
                   level: bytes = DiagnosticStatus.OK) -> DiagnosticArray:
    """A DiagnosticArray with one status of this node."""
    status = DiagnosticStatus(level=level, name=STATUS_NAME, message=message,
                              hardware_id='terrain',
                              values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])
    array = DiagnosticArray(status=[status])
    array.header.stamp = stamp(stamp_ns)
    array.header.frame_id = topics.FRAME_CHASSIS
    return array
