"""Build serialized (CDR) standard messages without rclpy (rosbags type store)."""
from __future__ import annotations

import numpy as np

from afv_data.bags.writer import jazzy_typestore

IMU_TYPE = 'sensor_msgs/msg/Imu'
NO_ORIENTATION = -1.0   # REP 145: covariance[0] = -1 means "this field is not provided"


def imu_bytes(stamp_ns: int, accel_z: float, frame_id: str, *, accel_x: float = 0.0,
              accel_y: float = 0.0, angular_velocity_known: bool = False) -> bytes:
    """CDR of a ``sensor_msgs/msg/Imu`` with only the linear acceleration filled in.

    Orientation is marked unknown (``orientation_covariance[0] = -1``), and so is the
    angular velocity unless ``angular_velocity_known``.
    """
    store = jazzy_typestore()
    types = store.types
    stamp_ns = int(stamp_ns)
    header = types['std_msgs/msg/Header'](
        stamp=types['builtin_interfaces/msg/Time'](sec=stamp_ns // 1_000_000_000,
                                                    nanosec=stamp_ns % 1_000_000_000),
        frame_id=frame_id)
    orientation_cov = np.zeros(9)
    orientation_cov[0] = NO_ORIENTATION
    angular_cov = np.zeros(9)
    if not angular_velocity_known:
        angular_cov[0] = NO_ORIENTATION
    vector = types['geometry_msgs/msg/Vector3']
    msg = types[IMU_TYPE](
        header=header,
        orientation=types['geometry_msgs/msg/Quaternion'](x=0.0, y=0.0, z=0.0, w=1.0),
        orientation_covariance=orientation_cov,
        angular_velocity=vector(x=0.0, y=0.0, z=0.0),
        angular_velocity_covariance=angular_cov,
        linear_acceleration=vector(x=float(accel_x), y=float(accel_y), z=float(accel_z)),
        linear_acceleration_covariance=np.zeros(9))
    return bytes(store.serialize_cdr(msg, IMU_TYPE))


def string_bytes(text: str) -> bytes:
    """CDR of a ``std_msgs/msg/String``."""
    store = jazzy_typestore()
    return bytes(store.serialize_cdr(store.types['std_msgs/msg/String'](data=text),
                                     'std_msgs/msg/String'))
