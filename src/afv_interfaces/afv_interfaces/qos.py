"""The QoS profiles of the graph, one per ``qos`` key of the topic table (afv_interfaces.names).

* ``simulation_chain`` (RELIABLE, KEEP_LAST 5000, VOLATILE) for every topic of the
  simulation chain (wheel inputs -> dynamics -> recorder, DAQ replay). A lost sample
  would make a run irreproducible, so these must not be best effort; the deep
  history absorbs bursts of the as-fast-as-possible mode.
* ``status`` (RELIABLE, KEEP_LAST 10) for low-rate status (comfort figures, diagnostics,
  progress).
* ``latched`` (RELIABLE, KEEP_LAST 1, TRANSIENT_LOCAL) for "latest value" topics that late
  joiners must still get (the optimiser result).
* ``clock`` (RELIABLE, KEEP_LAST 10) for /clock: rclpy's TimeSource subscribes BEST_EFFORT
  depth 1, which a RELIABLE publisher matches; reliable subscribers (the recorder) get every
  tick.
* ``run_status`` (RELIABLE, KEEP_LAST 2, TRANSIENT_LOCAL) for the terrain's run status: a
  late joiner (``ros2 topic echo --once``, a monitor, a recorder started late) gets the
  current run's 'started' and, once it ended, its 'done'. Volatile subscribers match it too.
* ``acknowledgement`` (RELIABLE, KEEP_LAST 100, TRANSIENT_LOCAL) for the consumers'
  acknowledged progress (fast-mode flow control, :mod:`afv_interfaces.flow`): a terrain
  started after a consumer still hears its announcement; the depth holds every ack a
  consumer sends within one flow window, so none is overwritten before the terrain takes it.
"""
from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from afv_interfaces.names import QOS_KEYS, TopicSpec, topic

SIMULATION_CHAIN = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=5000,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
STATUS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=10,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
LATCHED = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
CLOCK_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=10,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)

RUN_STATUS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=2,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
ACKNOWLEDGEMENT = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=100,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)

PROFILES: dict[str, QoSProfile] = {'simulation_chain': SIMULATION_CHAIN, 'status': STATUS,
                                   'latched': LATCHED, 'clock': CLOCK_QOS,
                                   'run_status': RUN_STATUS,
                                   'acknowledgement': ACKNOWLEDGEMENT}
assert tuple(PROFILES) == QOS_KEYS, 'one profile per qos key of the topic table'


def qos_for(spec: TopicSpec | str) -> QoSProfile:
    """The QoS profile of a topic of the table (its spec, or its name)."""
    if isinstance(spec, str):
        spec = topic(spec)
    return PROFILES[spec.qos]
