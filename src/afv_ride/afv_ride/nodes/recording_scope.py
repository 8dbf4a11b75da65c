"""What a recorder with the default ``topics`` (``[]``) records: its own graph (pure Python).

A recorder in a namespace (``-r __ns:=/vehicle_1``) records:

- every topic in its namespace (``/vehicle_1/...``, also deeper ones);
- a topic outside it (``/clock``, ``/tf``, ...) while every publisher of that topic is a
  node of its namespace (``/clock`` of its own fast-mode terrain, not another vehicle's):
  the messages of a topic carry no sender, so a topic that a node of another namespace
  also publishes cannot be split and is not recorded (it stops being recorded when such a
  publisher appears: ``foreign_publishers``);
- ``/diagnostics``, which every graph shares, message by message: only the statuses whose
  ``hardware_id`` (the publishing node's fully qualified name, ``/vehicle_1/dynamics``) is
  in its namespace (``own_statuses``).

A recorder in the root namespace ``/`` records every topic, as ``ros2 bag record -a``
does: everything is under ``/``, other vehicles' namespaces included. ``/rosout``,
``/parameter_events`` and the flow control's ``terrain/wheel_inputs/acknowledged`` are
never recorded by default. Explicit ``topics`` are recorded as given, whole.
"""
from __future__ import annotations

from collections.abc import Callable, Iterable

from afv_interfaces import names

IGNORED_TOPICS = frozenset({'/rosout', '/parameter_events'})

#: Every message of the topic goes into the bag.
WHOLE = 'whole'
#: Only the statuses of the namespace's own nodes (/diagnostics).
OWN_STATUSES = 'own statuses'


def in_namespace(name: str, namespace: str) -> bool:
    """``name`` (a topic, a node namespace or a fully qualified node name) is ``namespace``
    or under it; everything is under the root namespace ``/``.
    """
    namespace = namespace.rstrip('/')
    return not namespace or name == namespace or name.startswith(namespace + '/')


def fully_qualified(node_namespace: str, node_name: str) -> str:
    """``/vehicle_1/terrain`` from a publisher's node namespace and name (``/`` and ``''``
    are the root namespace).
    """
    return f'{node_namespace.rstrip("/")}/{node_name}'


def default_scope(topic: str, namespace: str,
                  publishers: Callable[[], Iterable[tuple[str, str]]]) -> str | None:
    """How a recorder in ``namespace`` with the default ``topics`` records ``topic``:
    :data:`WHOLE`, :data:`OWN_STATUSES` or None (not recorded). ``publishers()`` gives the
    topic's publishers as (node namespace, node name); asked only for a topic outside the
    namespace.
    """
    if topic in IGNORED_TOPICS or topic.endswith('/' + names.WHEEL_INPUTS_ACKNOWLEDGED):
        # flow control of the live graph, not data: a bag that held it would, replayed,
        # acknowledge samples on behalf of consumers that are not there
        return None
    if in_namespace(topic, namespace):
        return WHOLE
    if topic == names.DIAGNOSTICS:
        return OWN_STATUSES
    found = list(publishers())
    if found and not foreign_publishers(found, namespace):
        return WHOLE
    return None


def foreign_publishers(publishers: Iterable[tuple[str, str]], namespace: str) -> list[str]:
    """The fully qualified names of the publishers (node namespace, node name) outside
    ``namespace``.
    """
    return sorted(fully_qualified(ns, name) for ns, name in publishers
                  if not in_namespace(ns, namespace))


def own_statuses(hardware_ids: Iterable[str], namespace: str) -> list[bool]:
    """Per status: is it one of ``namespace``'s nodes (``hardware_id`` in the namespace)?"""
    return [in_namespace(hardware_id, namespace) if hardware_id.startswith('/') else False
            for hardware_id in hardware_ids]
