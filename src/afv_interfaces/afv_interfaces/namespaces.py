"""The ROS namespace of a composed graph (pure Python: the CLI checks it before rclpy loads)."""
from __future__ import annotations

import re

from afv_interfaces.errors import InputError

_NAMESPACE = re.compile(r'^(/[A-Za-z_][A-Za-z0-9_]*)+$')


class NamespaceError(InputError):
    """A namespace that is not a ROS namespace."""


def check_namespace(namespace: str | None, option: str = 'namespace') -> str:
    """``namespace`` as an absolute ROS namespace ('/' for none), or NamespaceError naming
    ``option``: 'vehicle_1' and '/vehicle_1/' give '/vehicle_1'.
    """
    if namespace is None or namespace.strip('/') == '':
        return '/'
    text = '/' + namespace.strip('/')
    if not _NAMESPACE.match(text):
        raise NamespaceError(
            f'{option}: {namespace!r} is not a ROS namespace (expected names of letters, '
            'digits and _, not starting with a digit, separated by /, e.g. /vehicle_1)')
    return text
