"""Serialized ``sensor_msgs/msg/Imu`` messages for a whole block of samples at once (no rclpy).

The importer's messages differ only in the stamp and ``linear_acceleration.z``, and their
CDR has a fixed size for a given ``frame_id``. :class:`ImuRecords` takes one message made
by the rosbags serializer (:func:`afv_data.bags.messages.imu_bytes`) as a template, finds
where the stamp's ``sec``, ``nanosec`` and the ``z`` value sit in it (by serializing
probe values and locating their bytes, so the layout is rosbags', not one written out
here), and fills those fields for a block with numpy: ~40 us of Python per message less.
"""
from __future__ import annotations

import struct

import numpy as np

from afv_data.bags.messages import imu_bytes

_PROBE_SEC = 0x7A3B5C1D            # int32, no zero byte
_PROBE_NANOSEC = 0x1B2C3D4E        # < 1e9, no zero byte
_PROBE_Z = -1.2345678901234567e-7  # a double without zero bytes


def _offset(template: bytes, probe: bytes, field: bytes) -> int:
    """Where ``field`` is in ``probe``: once, and nowhere else does ``probe`` differ."""
    at = probe.find(field)
    if at < 0 or probe.find(field, at + 1) >= 0 or len(probe) != len(template):
        raise RuntimeError('Imu CDR layout not as expected')      # pragma: no cover
    if template[:at] != probe[:at] or template[at + len(field):] != probe[at + len(field):]:
        raise RuntimeError('Imu CDR layout not as expected')      # pragma: no cover
    return at


class ImuRecords:
    """CDR bytes of Imu messages (acceleration z only, as ``imu_bytes``) for blocks of samples."""

    def __init__(self, frame_id: str) -> None:
        self.frame_id = frame_id
        template = imu_bytes(0, 0.0, frame_id)
        self.size = len(template)
        order = '<' if template[1] == 1 else '>'          # CDR_LE / CDR_BE encapsulation
        self._dtypes = (np.dtype(f'{order}i4'), np.dtype(f'{order}u4'), np.dtype(f'{order}f8'))
        self._sec = _offset(template, imu_bytes(_PROBE_SEC * 1_000_000_000, 0.0, frame_id),
                            struct.pack(f'{order}i', _PROBE_SEC))
        self._nanosec = _offset(template, imu_bytes(_PROBE_NANOSEC, 0.0, frame_id),
                                struct.pack(f'{order}I', _PROBE_NANOSEC))
        self._z = _offset(template, imu_bytes(0, _PROBE_Z, frame_id),
                          struct.pack(f'{order}d', _PROBE_Z))
        self._template = np.frombuffer(template, dtype=np.uint8)

    def block(self, stamps_ns: np.ndarray, accel_z: np.ndarray) -> bytes:
        """The messages for ``stamps_ns`` (int, >= 0, < 2^31 s) and ``accel_z`` [m/s^2].

        End to end: message ``i`` is ``result[i * size:(i + 1) * size]``.
        """
        stamps_ns = np.asarray(stamps_ns, dtype=np.int64)
        n = len(stamps_ns)
        out = np.tile(self._template, (n, 1))
        sec_type, nanosec_type, z_type = self._dtypes
        for offset, values in ((self._sec, (stamps_ns // 1_000_000_000).astype(sec_type)),
                               (self._nanosec, (stamps_ns % 1_000_000_000).astype(nanosec_type)),
                               (self._z, np.ascontiguousarray(accel_z, dtype=z_type))):
            out[:, offset:offset + values.itemsize] = values.view(np.uint8).reshape(n, -1)
        return out.tobytes()
