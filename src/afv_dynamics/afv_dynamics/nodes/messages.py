"""Conversions between ROS messages and the model core's arrays (unit-testable, no spinning)."""
from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from sensor_msgs.msg import Imu, JointState

from afv_dynamics.topics import WHEEL_NAMES

_WHEEL_INDEX = {name: i for i, name in enumerate(WHEEL_NAMES)}


class WheelInputError(ValueError):
    """A wheel-input message that cannot drive the model."""


def stamp_to_ns(stamp: Time) -> int:
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def ns_to_stamp(ns: int) -> Time:
    sec, nanosec = divmod(int(ns), 1_000_000_000)
    return Time(sec=sec, nanosec=nanosec)


def wheel_inputs_from_joint_state(msg: JointState) -> np.ndarray:
    """The 14 model inputs (7 road displacements, 7 road velocities) of a JointState.

    Names may come in any order but must be exactly wheel_1..wheel_7, with one
    position (m) and one velocity (m/s) each.
    """
    names = msg.name
    if len(names) == 7 and len(msg.position) == 7 and len(msg.velocity) == 7 and \
            tuple(names) == WHEEL_NAMES:      # the usual order: no reordering needed
        u = np.concatenate([msg.position, msg.velocity])
        if not np.all(np.isfinite(u)):
            raise WheelInputError(f'wheel inputs: expected finite values, got positions '
                                  f'{list(msg.position)} velocities {list(msg.velocity)}')
        return u
    names = list(names)
    if sorted(names) != sorted(WHEEL_NAMES):
        raise WheelInputError(f'wheel inputs: expected names {", ".join(WHEEL_NAMES)}, '
                              f'got {names}')
    if len(msg.position) != len(names) or len(msg.velocity) != len(names):
        raise WheelInputError(f'wheel inputs: expected {len(names)} positions and velocities, '
                              f'got {len(msg.position)} and {len(msg.velocity)}')
    u = np.empty(14)
    order = [_WHEEL_INDEX[n] for n in names]
    u[order] = msg.position
    u[[7 + i for i in order]] = msg.velocity
    if not np.all(np.isfinite(u)):
        raise WheelInputError(f'wheel inputs: expected finite values, got positions '
                              f'{list(msg.position)} velocities {list(msg.velocity)}')
    return u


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


def vertical_imu(stamp_ns: int, frame_id: str, accel_z: float) -> Imu:
    """An Imu carrying only a vertical acceleration (orientation and rates unknown)."""
    msg = Imu()
    msg.header.stamp = ns_to_stamp(stamp_ns)
    msg.header.frame_id = frame_id
    msg.orientation_covariance[0] = -1.0        # REP 145: no orientation estimate
    msg.angular_velocity_covariance[0] = -1.0   # no angular rate either
    msg.linear_acceleration.z = float(accel_z)
    return msg


def diagnostic_array(stamp_ns: int, statuses: Sequence[DiagnosticStatus]) -> DiagnosticArray:
    msg = DiagnosticArray()
    msg.header.stamp = ns_to_stamp(stamp_ns)
    msg.status = list(statuses)
    return msg


def diagnostic_status(name: str, hardware_id: str, level: bytes, message: str,
                      values: dict[str, object]) -> DiagnosticStatus:
    def text(value: object) -> str:
        # Diagnostics values are text: booleans as in YAML/JSON, None (unknown) as 'unknown'.
        if isinstance(value, bool):
            return 'true' if value else 'false'
        if value is None:
            return 'unknown'
        if isinstance(value, float):
            return repr(value) if math.isfinite(value) else 'nan'
        return str(value)

    return DiagnosticStatus(level=level, name=name, message=message, hardware_id=hardware_id,
                            values=[KeyValue(key=k, value=text(v)) for k, v in values.items()])


def diagnostic_values(status: DiagnosticStatus) -> dict[str, str]:
    return {kv.key: kv.value for kv in status.values}
