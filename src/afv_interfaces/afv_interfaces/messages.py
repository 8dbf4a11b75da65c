"""Message helpers every node shares: one stamp converter, one diagnostics builder, the
JointState/Imu builders of the graph's topics (unit-testable, no spinning).
"""
from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from sensor_msgs.msg import Imu, JointState

from afv_interfaces.names import FRAME_CHASSIS

NS_PER_S = 1_000_000_000


def stamp_to_ns(stamp: Time) -> int:
    """Integer nanoseconds of a builtin_interfaces/Time."""
    return int(stamp.sec) * NS_PER_S + int(stamp.nanosec)


def ns_to_stamp(ns: int) -> Time:
    """builtin_interfaces/Time from integer nanoseconds."""
    sec, nanosec = divmod(int(ns), NS_PER_S)
    return Time(sec=sec, nanosec=nanosec)


def joint_state(stamp_ns: int, frame_id: str, names: Sequence[str], position: Sequence[float],
                velocity: Sequence[float] = (), effort: Sequence[float] = ()) -> JointState:
    msg = JointState()
    msg.header.stamp = ns_to_stamp(stamp_ns)
    msg.header.frame_id = frame_id
    msg.name = list(names)
    msg.position = [float(v) for v in position]
    msg.velocity = [float(v) for v in velocity]
    msg.effort = [float(v) for v in effort]
    return msg


def wheel_input_message(stamp_ns: int, names: Sequence[str], displacement: Sequence[float],
                        velocity: Sequence[float]) -> JointState:
    """One terrain sample: position = road displacement a_i (m), velocity = da_i/dt (m/s)."""
    message = JointState(name=list(names), position=list(displacement), velocity=list(velocity))
    message.header.stamp = ns_to_stamp(stamp_ns)
    message.header.frame_id = FRAME_CHASSIS
    return message


def vertical_imu(stamp_ns: int, frame_id: str, accel_z: float) -> Imu:
    """An Imu carrying only a vertical acceleration (orientation and rates unknown)."""
    msg = Imu()
    msg.header.stamp = ns_to_stamp(stamp_ns)
    msg.header.frame_id = frame_id
    msg.orientation_covariance[0] = -1.0        # REP 145: no orientation estimate
    msg.angular_velocity_covariance[0] = -1.0   # no angular rate either
    msg.linear_acceleration.z = float(accel_z)
    return msg


def diagnostic_text(value: object) -> str:
    """A diagnostics value as text: booleans as in YAML/JSON, None (unknown) as 'unknown'."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if value is None:
        return 'unknown'
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else 'nan'
    return str(value)


def diagnostic_status(name: str, hardware_id: str, level: bytes, message: str,
                      values: Mapping[str, object]) -> DiagnosticStatus:
    """One status; ``hardware_id`` is the publishing node's fully qualified name
    (``/dynamics``, ``/vehicle_1/dynamics``: a namespaced recorder keeps its own by it).
    """
    return DiagnosticStatus(level=level, name=name, message=message, hardware_id=hardware_id,
                            values=[KeyValue(key=k, value=diagnostic_text(v))
                                    for k, v in values.items()])


def diagnostic_array(stamp_ns: int, statuses: Sequence[DiagnosticStatus],
                     frame_id: str = '') -> DiagnosticArray:
    msg = DiagnosticArray()
    msg.header.stamp = ns_to_stamp(stamp_ns)
    msg.header.frame_id = frame_id
    msg.status = list(statuses)
    return msg


def diagnostic_values(status: DiagnosticStatus) -> dict[str, str]:
    return {kv.key: kv.value for kv in status.values}
