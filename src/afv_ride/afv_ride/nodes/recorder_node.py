"""Bag recorder: subscribes raw (serialized) to topics and writes them into a rosbag2 MCAP bag.

Like rosbag2's recorder, each topic is subscribed with a QoS compatible with what
its publishers offer (RELIABLE only if every publisher is reliable, TRANSIENT_LOCAL
only if every publisher is), the message class is imported from its type name, and
each message is written as received (CDR bytes) with the receive time of the node
clock (simulation time when ``use_sim_time``).

Parameters: ``bag_path`` (output directory; ``''``, the default, is a fresh
``bags/runs/ride_<UTC time>[_<namespace>]``, so that a ``ros2 param dump`` of a recorder
loads again with ``--params-file``: the path in use is in the log line ``recording into``
and in every status), ``topics`` (names, relative ones in the node's namespace as the
graph's topics are; empty = the graph of the node's namespace, see
:mod:`afv_ride.nodes.recording_scope`: in ``/`` every topic discovered, except ``/rosout`` and
``/parameter_events``; in ``/vehicle_1`` its topics, the global ones its nodes alone
publish such as ``/clock``, and its own nodes' statuses on ``/diagnostics``),
``discovery_period_s`` (graph polling and chunk flush period, on the steady clock even
with ``use_sim_time``), ``run_metadata`` (a JSON object, stored in the bag's custom data
under ``run_metadata``), ``chunk_compression`` (``zstd``, the default, or ``none``: how
the bag's MCAP chunks are stored). Every parameter has a value (``topics``: ``[]``), so
``ros2 param get/dump`` show them all; a refused value stops the node with one line and
status 2 before any bag exists.

Every ``discovery_period_s`` the node reports the messages written so far per topic on
/diagnostics (status ``recorder: bag``, one value per topic), as ROS drivers report.

The terrain's runs (own methods at the end, :mod:`afv_ride.nodes.run_tally`): the recorder
acknowledges the wheel inputs it has written (fast-mode flow control,
:mod:`afv_interfaces.flow`; it announces itself once it records its ``topics``, see
``_ready_to_announce``); with ``exit_when_done`` main() returns once the terrain's run is in
the bag to its end; the bag's custom data carry ``completeness`` (``unfinished`` while
writing, then ``complete``, ``interrupted`` with ``interrupted_by``, or ``incomplete``) as
an import's do (:mod:`afv_data.bags.completeness`).

Ctrl-C and SIGTERM (any number of them) end the spin, and ``main`` closes the writer
before the context goes (``afv_interfaces.runner.run_node``), so the bag is complete.
The bag is on disk from the start: its MCAP header when the node logs ``recording into
BAG``, each topic's schema and channel when it logs ``recording TOPIC``, then chunk by
chunk. After a SIGKILL at any moment ``afv-ride daq recover BAG`` repairs it; what is
lost is the open chunk (under 64 KiB, and at most the last ``discovery_period_s``).
"""
from __future__ import annotations

import importlib
import json
import sys
from dataclasses import dataclass

import rclpy.logging
from afv_data.bag_options import CHUNK_COMPRESSIONS, DEFAULT_CHUNK_COMPRESSION, fresh_bag_path
from afv_data.bags import BagError, BagExistsError, BagWriter
from afv_data.bags.completeness import COMPLETENESS_KEY, UNFINISHED
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.node import Node, NodeNameNonExistentError
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from std_msgs.msg import Header

from afv_interfaces import names
from afv_interfaces.flow import ACK_PERIOD_S, Acknowledger
from afv_interfaces.messages import (
    diagnostic_array,
    diagnostic_status,
    diagnostic_values,
    ns_to_stamp,
    stamp_to_ns,
)
from afv_interfaces.qos import qos_for
from afv_interfaces.ros_parameters import check_update, current, declare
from afv_interfaces.specs import Settings, SpecError, setting
from afv_ride.nodes import recording_scope
from afv_ride.nodes.run_tally import RunTally, header_stamp_ns

#: BagWriter.small_chunks false: the installed rosbags lacks what the bag's kill safety uses.
KILL_SAFETY_LOST = ('kill safety lost: this rosbags version does not expose its MCAP chunks, '
                    'so after a SIGKILL everything since rosbags last wrote a chunk is lost '
                    '(a clean stop still closes a complete bag)')
SUBSCRIPTION_DEPTH = 5000     # as qos.SIMULATION_CHAIN: absorbs bursts of fast replays
#: exit_when_done: once the run's data is in, how long (steady s) to wait for the dynamics
#: node's final status before ending anyway.
FINAL_STATUS_GRACE_S = 5.0
FINAL_LABELS = ('final', 'incomplete')      # the dynamics node's end-of-run comfort labels


def own_statuses_only(data: bytes, namespace: str) -> bytes | None:
    """A serialized DiagnosticArray with only the statuses of ``namespace``'s nodes (the
    bytes as received when they all are; None when none is).
    """
    array = deserialize_message(data, DiagnosticArray)
    keep = recording_scope.own_statuses([s.hardware_id for s in array.status], namespace)
    if all(keep):
        return data if keep else None
    if not any(keep):
        return None
    array.status = [s for s, k in zip(array.status, keep, strict=True) if k]
    return serialize_message(array)


def message_class(type_name: str) -> type:
    """Import the message class of ``'pkg/msg/Name'``; ``ValueError`` if that is impossible."""
    parts = type_name.split('/')
    if len(parts) != 3 or parts[1] != 'msg':
        raise ValueError(f'message type {type_name!r} is not of the form pkg/msg/Name')
    try:
        return getattr(importlib.import_module(f'{parts[0]}.msg'), parts[2])
    except (ImportError, AttributeError):
        raise ValueError(f'message type {type_name!r} cannot be imported') from None


def compatible_qos(offered: list[QoSProfile]) -> QoSProfile:
    """A subscription QoS that matches every offered profile (rosbag2's rule)."""
    reliable = bool(offered) and all(q.reliability == ReliabilityPolicy.RELIABLE for q in offered)
    latched = bool(offered) and all(q.durability == DurabilityPolicy.TRANSIENT_LOCAL
                                    for q in offered)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=SUBSCRIPTION_DEPTH,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


def _qos_time(duration) -> QosTime:
    ns = min(int(duration.nanoseconds), 2**63 - 1)
    return QosTime(ns // 1_000_000_000, ns % 1_000_000_000)


def to_bag_qos(profile: QoSProfile) -> Qos:
    """A QoS of rclpy as one of rosbags (same enumeration values)."""
    return Qos(QosHistory(int(profile.history)), int(profile.depth),
               QosReliability(int(profile.reliability)), QosDurability(int(profile.durability)),
               _qos_time(profile.deadline), _qos_time(profile.lifespan),
               QosLiveliness(int(profile.liveliness)),
               _qos_time(profile.liveliness_lease_duration),
               bool(profile.avoid_ros_namespace_conventions))


@dataclass(frozen=True)
class RecorderSettings(Settings):
    """The recorder's parameters (all but ``topics`` set at start only)."""

    bag_path: str = setting('', "Output bag directory (must not exist; never overwritten); '': "
                            'a fresh bags/runs/ride_<UTC time>[_<namespace>]', read_only=True)
    topics: tuple[str, ...] = setting(
        (), "Topics to record; empty = the graph of the node's namespace (in /: every topic "
        'discovered). New names are picked up at the next discovery.')
    discovery_period_s: float = setting(0.5, 'Period of graph discovery and of flushing the '
                                        'open bag chunk', unit='s', minimum=0.01,
                                        maximum=60.0, read_only=True)
    run_metadata: str = setting('{}', 'Run metadata as a JSON object, stored in the bag custom '
                                'data', read_only=True)
    chunk_compression: str = setting(
        DEFAULT_CHUNK_COMPRESSION, "How the bag's MCAP chunks are stored: "
        f'{" or ".join(CHUNK_COMPRESSIONS)} (zstd: about 9x smaller)',
        choices=CHUNK_COMPRESSIONS, read_only=True)
    exit_when_done: bool = setting(
        False, "End (main returns, the bag closed complete) once the terrain's run is done and "
        'recorded to its end: wheel inputs, the dynamics outputs and its final status',
        read_only=True)

    def check_together(self) -> None:
        try:
            ok = isinstance(json.loads(self.run_metadata), dict)
        except ValueError:
            ok = False
        if not ok:
            raise SpecError(f'run_metadata: {self.run_metadata!r} is not a JSON object')


class RecorderNode(Node):
    """Records topics into a bag; ``close()`` finishes the bag (also on ``destroy_node``)."""

    executable = 'recorder_node'

    def __init__(self, **kwargs) -> None:
        super().__init__(names.NODE_RECORDER, **kwargs)
        self.add_on_set_parameters_callback(self._validate)
        self._settings = declare(self, RecorderSettings)
        self._wanted = self._topic_list(self._settings.topics)
        self.add_post_set_parameters_callback(self._apply)
        self._writer: BagWriter | None = self._open_bag()
        self.bag_path = self._writer.path
        self._clock_handle = self.get_clock().handle
        self._recording: dict[str, object] = {}
        self._failed: set[str] = set()
        #: Default ``topics`` only: topics recorded as a whole although outside the
        #: namespace (their publishers are the namespace's nodes), and /diagnostics.
        self._outside: set[str] = set()
        self._status_filtered: set[str] = set()
        self._counts: dict[str, int] = {}
        #: Called with (topic, bytes) after each message is written: the composed graph's live
        #: view takes what the recorder receives instead of subscribing a second time.
        self.tap = None
        # Progress on /diagnostics (as ROS drivers report): what is in the bag so far.
        self._status_pub = self.create_publisher(DiagnosticArray, names.DIAGNOSTICS,
                                                 qos_for(names.DIAGNOSTICS))
        try:
            self._set_up_runs()
            period = self._settings.discovery_period_s
            # Housekeeping runs on the steady clock: with use_sim_time the node clock
            # stands still until /clock flows, which may wait for this very recorder.
            self._discovery_timer = self.create_timer(
                period, self._discover, clock=Clock(clock_type=ClockType.STEADY_TIME))
            what = (', '.join(self._wanted) if self._wanted else 'all topics'
                    if self.get_namespace() == '/' else f'the graph of {self.get_namespace()}')
            self.get_logger().info(f'recording into {self.bag_path} ({what})')
            if not self._writer.small_chunks:   # said once here, and in every status
                self.get_logger().warning(f'{self.bag_path}: {KILL_SAFETY_LOST}')
        except BaseException:
            self._writer.close()     # a signal or error during start-up: still a complete bag
            raise

    # --- parameters -------------------------------------------------------
    def _topic_list(self, value) -> list[str]:
        """The wanted topics as resolved names: a relative one ('dynamics/seat/imu', as in
        afv_interfaces.names) is in this node's namespace, as the graph's publishers are.
        """
        return [self.resolve_topic_name(name) for name in value or []]

    def _validate(self, params: list[Parameter]) -> SetParametersResult:
        for p in params:
            if p.name == 'topics':
                for name in p.value or []:
                    try:
                        valid = bool(name) and not name.startswith('~')
                        valid = valid and bool(self.resolve_topic_name(name))
                    except Exception:    # rclpy's RCLError: not a valid topic name
                        valid = False
                    if not valid:
                        return SetParametersResult(successful=False, reason=(
                            f'topics: {name!r} is not a topic name (expected a/b, relative to '
                            "the node's namespace, or /a/b; letters, digits and '_')"))
        return check_update(self, RecorderSettings, params)

    def _apply(self, params: list[Parameter]) -> None:
        self._settings = current(self, RecorderSettings)
        if any(p.name == 'topics' for p in params):
            self._wanted = self._topic_list(self._settings.topics)

    def _open_bag(self) -> BagWriter:
        """The bag writer on ``bag_path`` ('' or blank: a fresh path)."""
        path = self._settings.bag_path.strip() or fresh_bag_path(self.get_namespace())
        metadata = self._settings.run_metadata
        try:
            return BagWriter(path, custom_data={
                'run_metadata': metadata, 'recorder': 'afv_ride', COMPLETENESS_KEY: UNFINISHED,
                'topic': self.resolve_topic_name(names.WHEEL_INPUTS)},
                compression=self._settings.chunk_compression)
        except BagExistsError as exc:
            # e.g. a `ros2 param dump` of the recorder that wrote it, loaded again
            raise BagExistsError(f"bag_path: {exc}; give another bag_path, or bag_path '' "
                                 'for a fresh one under bags/runs') from None

    # --- discovery and recording -----------------------------------------
    def discover(self) -> None:
        """Subscribe now to the wanted topics that have publishers (the timer does it every
        ``discovery_period_s``, with the chunk flush and the status).
        """
        if self._writer is None or not self.context.ok():
            return
        for topic, types in self.get_topic_names_and_types():
            if topic in self._recording or topic in self._failed:
                continue
            if self._wanted and topic not in self._wanted:
                continue
            if not self._wanted:
                scope = recording_scope.default_scope(
                    topic, self.get_namespace(),
                    lambda t=topic: self._publisher_names(t))
                if scope is None:
                    continue
                self._mark_scope(topic, scope)
            publishers = self.get_publishers_info_by_topic(topic)
            if not publishers:
                continue        # only subscribers so far: no offered QoS to match yet
            self._subscribe(topic, types, publishers)

    def _publisher_names(self, topic: str) -> list[tuple[str, str]]:
        return [(p.node_namespace, p.node_name)
                for p in self.get_publishers_info_by_topic(topic)]

    def _mark_scope(self, topic: str, scope: str) -> None:
        """Remember how a topic of the default selection is recorded (recording_scope)."""
        if scope == recording_scope.OWN_STATUSES:
            self._status_filtered.add(topic)
        elif not recording_scope.in_namespace(topic, self.get_namespace()):
            self._outside.add(topic)

    def _drop_shared_topics(self) -> None:
        """Stop recording a topic outside the namespace once a node of another namespace
        publishes it too (another vehicle's /clock): its messages cannot be told apart.
        """
        for topic in sorted(self._outside & set(self._recording)):
            foreign = recording_scope.foreign_publishers(self._publisher_names(topic),
                                                         self.get_namespace())
            if foreign:
                self.destroy_subscription(self._recording.pop(topic))
                self._failed.add(topic)
                self.get_logger().warning(
                    f'no longer recording {topic}: {", ".join(foreign)} (outside '
                    f'{self.get_namespace()}) publishes it too (remap it into the namespace, '
                    f'e.g. -r {topic}:={self.get_namespace()}{topic}, or name it in topics)')

    def matched_publishers(self, topic: str) -> int:
        """Publishers matched by the subscription to ``topic`` (a resolved name; 0 while it
        is not subscribed): the evidence that its messages will be recorded.
        """
        subscription = self._recording.get(topic)
        return 0 if subscription is None else subscription.get_publisher_count()

    def _discover(self) -> None:
        if self._writer is None or not self.context.ok():
            return
        self._writer.flush()
        self._publish_status()
        self._drop_shared_topics()
        self.discover()

    def _subscribe(self, topic: str, types: list[str], publishers) -> None:
        if len(types) != 1:
            self._failed.add(topic)
            self.get_logger().error(f'not recording {topic}: several types {types}')
            return
        try:
            msg_class = message_class(types[0])
            offered = [p.qos_profile for p in publishers]
            try:
                bag_qos = [to_bag_qos(q) for q in offered]
            except (ValueError, TypeError, OverflowError):
                bag_qos = []
            self._writer.add_topic(topic, types[0], offered_qos_profiles=bag_qos)
        except (ValueError, BagError) as exc:
            self._failed.add(topic)
            self.get_logger().error(f'not recording {topic}: {exc}')
            return
        self._counts[topic] = 0
        self._recording[topic] = self.create_subscription(
            msg_class, topic, lambda data, t=topic: self._on_message(t, data),
            compatible_qos(offered), raw=True)
        self.get_logger().info(f'recording {topic} ({types[0]})')

    def _on_message(self, topic: str, data: bytes) -> None:
        if self._writer is None:
            return
        if topic in self._status_filtered:
            data = own_statuses_only(data, self.get_namespace())
            if data is None:
                return          # only other namespaces' statuses
        try:
            # The clock handle's get_now() is the node clock (sim time with use_sim_time)
            # without building an rclpy Time per message.
            self._writer.write(topic, self._clock_handle.get_now().nanoseconds, data)
        except (BagError, OSError) as exc:
            self.get_logger().error(f'{topic}: message not written: {exc}')
            return
        self._counts[topic] += 1
        self._written(topic, data)
        if self.tap is not None:
            self.tap(topic, data)

    def _publish_status(self) -> None:
        """The messages written per topic, on /diagnostics (each period: late joiners too)."""
        total = sum(self._counts.values())
        level, message = DiagnosticStatus.OK, f'{total} messages on {len(self._counts)} topics'
        values = {'bag_path': str(self.bag_path), **self._counts}
        if self._writer is not None and not self._writer.small_chunks:
            level, values['kill_safety'] = DiagnosticStatus.WARN, KILL_SAFETY_LOST
        self._status_pub.publish(diagnostic_array(
            self._clock_handle.get_now().nanoseconds, [diagnostic_status(
                f'{self.get_name()}: bag', self.get_fully_qualified_name(), level,
                f'{message} in {self.bag_path}', values)]))

    # --- results and shutdown ---------------------------------------------
    @property
    def message_counts(self) -> dict[str, int]:
        """Messages written so far, per topic."""
        return dict(self._counts)

    @property
    def recorded_topics(self) -> list[str]:
        return sorted(self._recording)

    def close(self) -> None:
        """Stop recording and finish the bag (idempotent), with its completeness mark."""
        writer, self._writer = self._writer, None
        if writer is None:
            return
        self._mark(writer)
        self._discovery_timer.cancel()
        for sub in self._recording.values():
            self.destroy_subscription(sub)
        self._recording.clear()
        writer.close()
        # The node's logger also publishes on /rosout, which fails loudly ("Failed to
        # publish log message to rosout") once the context is gone: then log to the
        # console only, through a logger that has no /rosout publisher.
        logger = (self.get_logger() if self.context.ok()
                  else rclpy.logging.get_logger(f'{self.get_logger().name}.close'))
        logger.info(f'bag {self.bag_path} closed: {self._counts}')

    def destroy_node(self) -> None:
        self.close()
        super().destroy_node()

    # --- the terrain's runs: acknowledgements, the end of a run, the bag's mark ------------
    def _set_up_runs(self) -> None:
        """Run tracking (afv_ride.nodes.run_tally) and flow control (afv_interfaces.flow)."""
        self.tally = RunTally()
        #: The signal that stopped the node (run_node sets it), for an interrupted bag's mark.
        self.stopped_by: str | None = None
        self._wheel_topic = self.resolve_topic_name(names.WHEEL_INPUTS)
        self._followed = (self.resolve_topic_name(names.SEAT_IMU),
                          self.resolve_topic_name(names.HEAD_IMU))
        self._comfort_topic = self.resolve_topic_name(names.COMFORT)
        self._final_status_ns: int | None = None    # the dynamics' final comfort, its stamp
        self._data_in_since: float | None = None    # steady s: the run's data all written
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        # This consumer announces itself (afv_interfaces.flow) only once it records the wheel
        # inputs and, when another consumer (the dynamics node) has announced itself, that
        # node's seat and head accelerations: a terrain that starts on the announcements
        # then loses none of them to a subscription made too late.
        self._ack_pub = self.create_publisher(Header, names.WHEEL_INPUTS_ACKNOWLEDGED,
                                              qos_for(names.WHEEL_INPUTS_ACKNOWLEDGED))
        self._acker = Acknowledger()
        self._announced = False
        self._other_consumers: set[str] = set()
        if not self._wanted:        # recording everything: learn who else consumes
            self.create_subscription(Header, names.WHEEL_INPUTS_ACKNOWLEDGED,
                                     self._on_other_ack,
                                     qos_for(names.WHEEL_INPUTS_ACKNOWLEDGED))
        self.create_subscription(DiagnosticArray, names.TERRAIN_STATUS, self._on_run_status,
                                 qos_for(names.TERRAIN_STATUS))
        self.create_timer(ACK_PERIOD_S, self._on_ack_timer, clock=self._steady)

    def _acknowledge(self, stamp_ns: int | None, announce: bool = False) -> None:
        # Only while a terrain listens (the announcement always: it is latched for one that
        # comes later); in the composed graph no ack is sent.
        if stamp_ns is not None and self._announced and self.context.ok() and (
                announce or self._ack_pub.get_subscription_count()):
            self._ack_pub.publish(Header(stamp=ns_to_stamp(stamp_ns),
                                         frame_id=self.get_fully_qualified_name()))

    def _on_other_ack(self, msg: Header) -> None:
        if msg.frame_id and msg.frame_id != self.get_fully_qualified_name() and \
                msg.frame_id not in self._other_consumers:
            self._other_consumers.add(msg.frame_id)
            # a new consumer (the dynamics node) made its outputs before announcing itself:
            # record them now, not at the next discovery period
            self.discover()
            # what it publishes of the followed topics must be in the bag for a complete
            # run, even if none of it arrived (subscribed too late): never labelled complete
            namespace, _, name = msg.frame_id.rpartition('/')
            try:
                published = {topic for topic, _ in self.get_publisher_names_and_types_by_node(
                    name, namespace or '/')}
            except NodeNameNonExistentError:        # it left the graph meanwhile
                published = set()
            self.tally.expected |= published & set(self._followed)

    def _ready_to_announce(self) -> bool:
        """The wheel inputs are recorded, and: with ``topics`` given, every one of them
        (but /clock, which only a fast-mode terrain publishes); with every topic, the
        seat and head accelerations once another consumer (the dynamics node) announced or
        they have a publisher.
        """
        if self._wheel_topic not in self._recording:
            return False
        if self._wanted:
            clock = self.resolve_topic_name(names.CLOCK)
            return all(self.matched_publishers(t) > 0 for t in self._wanted if t != clock)
        dynamics_there = bool(self._other_consumers) or any(
            self.count_publishers(t) for t in self._followed)
        return not dynamics_there or all(self.matched_publishers(t) > 0 for t in self._followed)

    def _on_ack_timer(self) -> None:
        if not self._announced:
            if self._writer is None:
                return
            self.discover()     # sooner than the discovery period: the graph waits for this
            if not self._ready_to_announce():
                return
            self._announced = True
            self._acknowledge(self._acker.last_ns or 0, announce=True)
            return
        self._acknowledge(self._acker.due())

    def _on_run_status(self, msg: DiagnosticArray) -> None:
        stamp_ns = stamp_to_ns(msg.header.stamp)
        for status in msg.status:
            if status.message == names.RUN_STARTED:
                samples = diagnostic_values(status).get('samples')
                self.tally.started(stamp_ns, int(samples) if str(samples).isdigit() else None)
                if self._writer is not None:
                    # what the run's terrain publishes beside its samples (/clock in fast
                    # mode): recorded from now, not from the next discovery period
                    self.discover()
            elif status.message == names.RUN_DONE:
                self.tally.done(stamp_ns)

    def _written(self, topic: str, data: bytes) -> None:
        """A message is in the bag: count it for its run, acknowledge a wheel input."""
        if topic == self._wheel_topic:
            stamp_ns = header_stamp_ns(data)
            if stamp_ns is not None:
                self.tally.wheel_input(stamp_ns)
                self._acknowledge(self._acker.processed(stamp_ns))
        elif topic in self._followed:
            stamp_ns = header_stamp_ns(data)
            if stamp_ns is not None:
                self.tally.follower(topic, stamp_ns)
        elif topic == self._comfort_topic:
            self._on_comfort(data)

    def _on_comfort(self, data: bytes) -> None:
        from rclpy.serialization import deserialize_message  # a few messages per run
        try:
            msg = deserialize_message(data, DiagnosticArray)
        except Exception:        # not a DiagnosticArray: nothing to learn from it
            return
        if any(s.message in FINAL_LABELS for s in msg.status):
            self._final_status_ns = stamp_to_ns(msg.header.stamp)

    @property
    def run_recorded(self) -> bool:
        """The terrain's last run is in the bag to its end: its wheel inputs, the dynamics
        outputs recorded here, and the dynamics node's final status (when comfort is
        recorded; at most FINAL_STATUS_GRACE_S after the rest is in).
        """
        # the outputs of a dynamics node still there (one that died is not waited for)
        followed = [t for t in self._followed if (not self._wanted or t in self._wanted)
                    and self.count_publishers(t) > 0]
        if not self.tally.recorded(followed):
            self._data_in_since = None
            return False
        run = self.tally.current
        if (self._wanted and self._comfort_topic not in self._wanted) or \
                self.count_publishers(self._comfort_topic) == 0 or (
                self._final_status_ns is not None and self._final_status_ns >= run.done_ns):
            return True
        now = self._steady.now().nanoseconds * 1e-9
        if self._data_in_since is None:
            self._data_in_since = now
        if now - self._data_in_since < FINAL_STATUS_GRACE_S:
            return False
        self.get_logger().warning(
            f'no final status of the dynamics node on {self._comfort_topic} within '
            f'{FINAL_STATUS_GRACE_S:g} s of the run\'s last sample: ending without it')
        return True

    @property
    def exit_when_done(self) -> bool:
        return self._settings.exit_when_done

    def _mark(self, writer: BagWriter) -> None:
        """The bag's completeness mark (afv_ride.nodes.run_tally) as it closes."""
        self._acknowledge(self._acker.due())
        try:
            for key, value in self.tally.mark(self.stopped_by).items():
                writer.set_custom_data(key, value)
        except (BagError, OSError) as exc:
            self.get_logger().error(f'{self.bag_path}: completeness mark not written: {exc}')


def main(args: list[str] | None = None) -> int:
    from afv_interfaces.runner import events_executor, run_node
    # run_node: a stop signal ends the spin between two callbacks; the bag is closed
    # (node.close) with the context still valid, whatever further signals arrive.
    return run_node(RecorderNode, args, executor=events_executor,
                    until=lambda node: node.exit_when_done and node.run_recorded)

if __name__ == '__main__':
    sys.exit(main())
