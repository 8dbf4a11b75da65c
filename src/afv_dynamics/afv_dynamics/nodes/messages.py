"""Wheel-input messages -> the model core's input array (unit-testable, no spinning).

The builders and the stamp and diagnostics helpers every node shares are in
:mod:`afv_interfaces.messages`.
"""
from __future__ import annotations

import numpy as np
from sensor_msgs.msg import JointState

from afv_interfaces.errors import InputError
from afv_interfaces.names import WHEEL_NAMES

_WHEEL_INDEX = {name: i for i, name in enumerate(WHEEL_NAMES)}


class WheelInputError(InputError):
    """A wheel-input message that cannot drive the model."""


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
