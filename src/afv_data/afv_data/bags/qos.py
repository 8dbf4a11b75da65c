"""QoS profiles as rosbag2 writes them (``offered_qos_profiles``), to and from rosbags ``Qos``.

rosbag2 metadata version 9 (and the channel metadata of its MCAP files) holds each
profile as a mapping with the enums spelled as lower-case names; versions 4-8 as
integers. :func:`qos_dicts` writes the version-9 form, :func:`qos_text` its YAML text
(the channel metadata), :func:`parse_qos` reads either form back. Built on the public
``rosbags.interfaces`` types only (rosbags' own helpers are not in its public API).
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from enum import IntEnum
from io import StringIO

from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from ruamel.yaml import YAML, YAMLError


class QosParseError(ValueError):
    """The text is not a list of rosbag2 QoS profiles."""


def _duration(t: QosTime) -> dict[str, int]:
    return {'sec': t.sec, 'nsec': t.nsec}


def qos_dicts(profiles: Sequence[Qos]) -> list[dict]:
    """The profiles as rosbag2 metadata version 9 lists them (enums by lower-case name)."""
    return [{'history': q.history.name.lower(), 'depth': q.depth,
             'reliability': q.reliability.name.lower(),
             'durability': q.durability.name.lower(),
             'deadline': _duration(q.deadline), 'lifespan': _duration(q.lifespan),
             'liveliness': q.liveliness.name.lower(),
             'liveliness_lease_duration': _duration(q.liveliness_lease_duration),
             'avoid_ros_namespace_conventions': q.avoid_ros_namespace_conventions}
            for q in profiles]


def qos_text(profiles: Sequence[Qos]) -> str:
    """:func:`qos_dicts` as YAML block text, stripped (``'[]'`` for none)."""
    yaml = YAML(typ='safe')
    yaml.default_flow_style = False
    stream = StringIO()
    yaml.dump(qos_dicts(profiles), stream)
    return stream.getvalue().strip()


def _enum(kind: type[IntEnum], value: object) -> IntEnum:
    try:
        if isinstance(value, int):
            return kind(value)
        return kind.__members__[str(value).upper()]
    except (KeyError, ValueError):
        return kind.UNKNOWN     # as rosbag2 reads a value it does not know


def _time(item: Mapping, key: str) -> QosTime:
    return QosTime(int(item[key]['sec']), int(item[key]['nsec']))


def parse_qos(profiles: str | Sequence[Mapping]) -> list[Qos]:
    """Profiles from YAML text or already-loaded mappings (metadata versions 4-9).

    Raises :class:`QosParseError` if it is not a list of complete profiles.
    """
    if not profiles:
        return []
    try:
        items = YAML(typ='safe').load(profiles) if isinstance(profiles, str) else profiles
        if not items:
            return []
        return [Qos(_enum(QosHistory, item['history']), int(item['depth']),
                    _enum(QosReliability, item['reliability']),
                    _enum(QosDurability, item['durability']), _time(item, 'deadline'),
                    _time(item, 'lifespan'), _enum(QosLiveliness, item['liveliness']),
                    _time(item, 'liveliness_lease_duration'),
                    bool(item['avoid_ros_namespace_conventions']))
                for item in items]
    except (YAMLError, KeyError, TypeError, ValueError) as exc:
        raise QosParseError(f'offered_qos_profiles is not a list of QoS profiles: '
                            f'{exc}') from None
