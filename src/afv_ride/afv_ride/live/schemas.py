"""ROS 2 message definitions as Foxglove (and MCAP) ``ros2msg`` schemas.

A ``ros2msg`` schema is the message's own ``.msg`` text followed by the text of every message
type it uses, each after a line of 80 ``=`` and a ``MSG: pkg/Name`` line: what rosbag2 and
foxglove_bridge write and what the Foxglove app (and ``mcap_ros2``) parse. The definitions
come from rosbags' ROS 2 Jazzy type store; a type it does not know is read from the ``.msg``
files of the installed packages (``<prefix>/share/<pkg>/msg/<Name>.msg`` for the prefixes of
``AMENT_PREFIX_PATH`` and this Python's prefix, where the ROS 2 wheels put them).
"""
from __future__ import annotations

import os
import re
import sys
from collections.abc import Iterable
from functools import lru_cache
from pathlib import Path

from rosbags.typesys import Stores, TypesysError, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from afv_ride.live.errors import LiveViewError

SCHEMA_ENCODING = 'ros2msg'
MESSAGE_ENCODING = 'cdr'
#: Dependencies a definition may pull from .msg files before we give up (a cycle, a typo).
MAX_DEPENDENCIES = 64


def _search_prefixes() -> list[Path]:
    prefixes = [Path(p) for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
    return prefixes + [Path(sys.prefix)]


@lru_cache(maxsize=1)
def _typestore() -> Typestore:
    # A store of our own: types read from .msg files are registered here, not in the one
    # the bag writer shares.
    return get_typestore(Stores.ROS2_JAZZY)


def _msg_file(msgtype: str, prefixes: Iterable[Path]) -> Path | None:
    parts = msgtype.split('/')
    if len(parts) == 2:
        parts = [parts[0], 'msg', parts[1]]
    if len(parts) != 3 or parts[1] != 'msg':
        return None
    for prefix in prefixes:
        path = prefix / 'share' / parts[0] / 'msg' / f'{parts[2]}.msg'
        if path.is_file():
            return path
    return None


def message_definition(msgtype: str, prefixes: Iterable[Path] | None = None) -> str:
    """The ``ros2msg`` definition of ``msgtype`` (``'sensor_msgs/msg/Imu'``) with its
    dependencies; :class:`LiveViewError` if neither the type store nor an installed ``.msg``
    file defines it (or a type it uses).
    """
    store = _typestore()
    search = list(_search_prefixes() if prefixes is None else prefixes)
    for _ in range(MAX_DEPENDENCIES):
        try:
            text, _ = store.generate_msgdef(msgtype, ros_version=2)
            return text
        except TypesysError as exc:  # the type, or one it uses, is unknown to the store
            found = re.search(r"Type '([^']+)' is unknown", str(exc))
            if found is None:
                raise LiveViewError(f'{msgtype}: no message definition ({exc})') from None
            missing = found[1]
        path = _msg_file(missing, search)
        if path is None:
            raise LiveViewError(
                f'{msgtype}: no message definition for {missing} (not a ROS 2 Jazzy type '
                'known to rosbags, and no share/<pkg>/msg/<Name>.msg under '
                f'{", ".join(str(p) for p in search)}); source the workspace that builds it')
        try:
            store.register(get_types_from_msg(path.read_text(), missing))
        except TypesysError as exc:
            raise LiveViewError(f'{msgtype}: {path} is not a valid message definition '
                                f'({exc})') from None
    raise LiveViewError(f'{msgtype}: more than {MAX_DEPENDENCIES} message types to read')
