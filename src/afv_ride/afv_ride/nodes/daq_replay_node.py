"""DAQ replay: plays a recording bag (e.g. from ``afv-ride daq import``) into the graph.

Timing: the bag's record (log) times, at ``playback_rate`` x real time on a steady timer;
or, with ``fast``, as fast as possible on simulation time: the node then publishes
``/clock`` (``CLOCK_QOS``) with the bag time of each message and is the
graph's clock owner (run the other nodes with ``use_sim_time``; this node itself
must not). ``start_offset_s`` skips the first seconds, ``loop`` starts again at the
end. Messages go out in batches on a 2 ms timer, so publish times jitter by a tick;
the sample times travel in the stamps.

Without ``restamp`` the serialized messages go out unchanged
(``Publisher.publish(bytes)``). With it each message that has a header is
deserialized, its ``header.stamp`` re-based to the graph's clock and serialized
again, keeping the recording's sample spacing exactly (divided by ``playback_rate``):

* real time: ``stamp = T0 + (t_bag - t_first) / playback_rate``, where ``T0`` is the node
  clock's ``now()`` when the first message goes out and ``t_first`` the bag time of
  that message (after ``start_offset_s``). A change of ``playback_rate`` while playing
  re-anchors at the current play position, so stamps stay continuous and increasing.
* ``fast``: ``stamp`` = the ``/clock`` value published for that message.

Loop: pass ``k`` (0, 1, ...) is shifted by ``k * (span + period)`` of bag time,
``span`` being last minus first played bag time and ``period`` the mean spacing of
the played messages (``span / (count - 1)``; 1 s for a single message). So
``/clock`` and restamped stamps keep increasing across the seam, the first message
of a pass following the last of the previous one by one period (divided by
``playback_rate``), and real-time pacing continues the same way. Without ``restamp`` the
messages' own (recorded) stamps repeat on every pass; ``/clock`` still moves
forward monotonically.

Topics: every topic of the bag, or those ``topics`` names (a list ``[/a, /b]`` or
``"/a,/b"``); bags that ``ros2 bag record -a`` wrote hold /rosout and
/parameter_events too, and they are played like the rest. A topic whose message
type is not installed is refused (ERROR naming it and its type) unless
``skip_unknown_types`` is set; then it is named in the log and the status and left
out. Topics keep the durability their publishers offered (/rosout: transient local).

Every message of the played topics goes out, in the bag's order (receive time; equal
times in record order), however many share one time. At the end of each pass the
count is checked against the bag's count for those topics (less the messages before
``start_offset_s``): a shortfall is an ERROR that says what was lost, never a
normal end of file.

A bag that cannot be played is refused at start, as any other bad start parameter: the
node raises :class:`~afv_data.bags.BagError` from its constructor and the executable prints
one line ``daq_replay_node: error: ...`` and exits 2 (no bag_path, a missing or unreadable
bag, no messages, a partial import without ``accept_partial``, a ``topics`` name not in
it, an uninstalled type, a graph topic of another type, a ``start_offset_s`` beyond its
last message: :class:`BagError`).

The timing (anchor, rate changes, loop shifts, catch-up, start offset) is a pure scheduler,
:class:`afv_data.daq.replay_schedule.ReplaySchedule`; this node reads the bag, asks it at
each tick which messages go out and with which stamps, and publishes them.

Status: ``diagnostic_msgs/DiagnosticArray`` on ``names.DAQ_STATUS`` (progress,
end of file; ERROR with the reason for what fails while playing: a truncated or corrupt
bag, a short read). Errors while playing are logged and reported, never raised out of the
executor; the executable then exits 1. ``done`` is true at the end (without ``loop``) or
after an error.
"""
from __future__ import annotations

import re
import sys
from collections.abc import Iterator, Sequence
from pathlib import Path

from afv_data.bags import (
    BagError,
    BagInfo,
    BagTopicError,
    BagTruncatedError,
    bag_info,
    read_messages,
    require_complete,
)
from afv_data.daq.replay_schedule import (  # noqa: F401 - FAST_BATCH: the node's batch
    FAST_BATCH,
    Release,
    ReplaySchedule,
)
from afv_data.daq.replay_settings import ReplaySettings
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import NameValidationException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile
from rclpy.serialization import deserialize_message, serialize_message
from rclpy.time import Time
from rosgraph_msgs.msg import Clock as ClockMsg

from afv_interfaces import names
from afv_interfaces.messages import diagnostic_array, diagnostic_status
from afv_interfaces.qos import SIMULATION_CHAIN, qos_for
from afv_interfaces.ros_parameters import declare
from afv_ride.nodes.recorder_node import message_class

TICK_S = 0.002              # steady timer period

#: Message type of each graph topic (docs/ARCHITECTURE.md); a bag that records one of
#: these topics with another type is refused instead of being published.
GRAPH_TOPIC_TYPES = {spec.absolute: spec.type for spec in names.TOPICS}


def start_offset_error(bag: str | Path, offset_s: float, info: BagInfo,
                       option: str = 'start_offset_s') -> BagError | None:
    """The refusal of an ``offset_s`` past the last message of ``bag`` (None if it is inside).

    The offset counts from the bag's first message; at the span exactly, the last message
    (and those sharing its time) is played.
    """
    if not info.message_count:
        return None
    if int(round(offset_s * 1e9)) > info.end_ns - info.start_ns:
        return BagError(
            f'{option} {offset_s:g} s is beyond the end of bag {bag}: it is '
            f'{info.duration_s:.6g} s long (first to last message), so nothing would be '
            'replayed')
    return None


def topic_list(value: str | Sequence[str] | None) -> list[str]:
    """``topics`` as given: a string array, or one string of names split by commas/spaces."""
    if value is None:
        return []
    if isinstance(value, str):
        return [t for t in re.split(r'[,\s]+', value) if t]
    return [str(t) for t in value if str(t)]


def unknown_types(info: BagInfo, selected: list[str]) -> list[tuple[str, str]]:
    """``(topic, type)`` of the ``selected`` topics whose message type is not installed."""
    unknown = []
    for topic in selected:
        try:
            message_class(info.topics[topic].msgtype)
        except ValueError:
            unknown.append((topic, info.topics[topic].msgtype))
    return unknown


def resolve_topic_name(name: str, node_name: str = names.NODE_DAQ_REPLAY,
                       namespace: str = '/') -> str:
    """The name a publisher of node ``node_name`` in ``namespace`` takes for ``name``.

    rcl's rules, which ``ros2 bag play`` applies to a bag's names too: a relative name
    (``AAA``) is resolved in the namespace (``/AAA`` in the root one), ``~/x`` under the
    node's name; an absolute name is kept. ValueError with rcl's reason for a name that
    is no valid ROS topic name (``a b``, ``1abc``, ``/a//b``, empty).
    """
    from rclpy.expand_topic_name import expand_topic_name
    from rclpy.validate_full_topic_name import validate_full_topic_name
    from rclpy.validate_topic_name import validate_topic_name
    try:
        validate_topic_name(name)
        resolved = expand_topic_name(name, node_name, namespace)
        validate_full_topic_name(resolved)
    except (NameValidationException, ValueError) as exc:
        # rclpy's texts: 'Invalid topic name: <why>:' plus a caret line, or '<why>, at x.c:N'
        why = str(exc).splitlines()[0].removeprefix('Invalid topic name: ').rstrip(':')
        raise ValueError(re.sub(r', at \S+:\d+$', '', why)) from None
    return resolved


def select_topics(bag: str | Path, info: BagInfo, wanted: list[str], skip_unknown: bool,
                  options: tuple[str, str] = ('topics', 'skip_unknown_types:=true'),
                  node_name: str = names.NODE_DAQ_REPLAY, namespace: str = '/'
                  ) -> tuple[list[str], list[tuple[str, str]]]:
    """The topics to play (as the bag names them) and those skipped for an uninstalled
    type; refusals as BagError.

    A wanted name selects the bag's topic of that name, or the one that resolves to the
    same name for this node (``AAA`` and ``/AAA`` alike in the root namespace). A bag topic
    to play whose name is no valid ROS name is refused (naming it). ``options`` name the two
    settings in the messages (node parameters, or CLI options).
    """
    def resolved(topic: str, in_bag: bool) -> str:
        try:
            return resolve_topic_name(topic, node_name, namespace)
        except ValueError as exc:
            if not in_bag:
                raise BagTopicError(f'{options[0]}: {topic!r} is not a valid ROS topic name '
                                    f'({exc})') from None
            raise BagTopicError(f'bag {bag}: topic {topic!r} is not a valid ROS topic name '
                                f'({exc}); choose the other topics with {options[0]}') from None
    by_resolved: dict[str, str] = {}
    for topic in info.topics:
        try:
            by_resolved.setdefault(resolve_topic_name(topic, node_name, namespace), topic)
        except ValueError:
            pass            # refused below if it is to be played
    chosen = [t if t in info.topics else by_resolved.get(resolved(t, False), t) for t in wanted]
    missing = [t for t, c in zip(wanted, chosen, strict=True) if c not in info.topics]
    if missing:
        raise BagTopicError(f'bag {bag}: topic(s) {", ".join(missing)} not in the bag '
                            f'(topics: {", ".join(info.topics) or "none"})')
    selected = list(dict.fromkeys(chosen)) if wanted else list(info.topics)
    for topic in selected:
        resolved(topic, True)
    unknown = unknown_types(info, selected)
    if unknown and not skip_unknown:
        names = ', '.join(f'{t} ({m})' for t, m in unknown)
        raise BagTopicError(
            f'bag {bag}: message type not installed for {names}; play the other topics with '
            f'{options[1]}, or choose the topics with {options[0]}')
    skipped = {t for t, _ in unknown}
    selected = [t for t in selected if t not in skipped]
    if not selected:
        raise BagTopicError(f'bag {bag}: no topic left to play (skipped for their types: '
                            f'{", ".join(sorted(skipped))})')
    return selected, unknown


def publisher_qos(offered: tuple) -> QoSProfile:
    """SIMULATION_CHAIN, transient local when every recorded publisher offered that.

    A latched topic (/rosout, a map) stays latched for late subscribers; a transient
    local publisher also serves volatile subscriptions.
    """
    qos = QoSProfile(history=SIMULATION_CHAIN.history, depth=SIMULATION_CHAIN.depth,
                     reliability=SIMULATION_CHAIN.reliability,
                     durability=SIMULATION_CHAIN.durability)
    if offered and all(getattr(q.durability, 'name', '') == 'TRANSIENT_LOCAL' for q in offered):
        qos.durability = DurabilityPolicy.TRANSIENT_LOCAL
    return qos


class DaqReplayNode(Node):
    executable = 'daq_replay_node'

    def __init__(self, **kwargs) -> None:
        super().__init__(names.NODE_DAQ_REPLAY, **kwargs)
        self.add_on_set_parameters_callback(self._validate)
        # playback_rate, fast, start_offset_s, ...: defaults, units and ranges from the spec
        # (the CLI's options too). Every parameter is declared (a bad one named) before the
        # bag is looked at: a missing bag_path is not the first thing said of a bad rate.
        settings = declare(self, ReplaySettings)
        self.declare_parameter('bag_path', '', ParameterDescriptor(
            description='Bag directory to play (required)', read_only=True))
        self.declare_parameter('topics', '', ParameterDescriptor(
            description='Topics to play: a list [/a, /b] or one string "/a,/b"; empty = every '
                        'topic of the bag', read_only=True, dynamic_typing=True))
        self.bag_path = self.get_parameter('bag_path').value
        self._fast, self._restamp = settings.fast, settings.restamp
        self._offset_ns = int(round(settings.start_offset_s * 1e9))
        self._wait_for = settings.wait_for_subscribers
        self._loop = settings.loop
        # the timing; its first_ns (the start offset) is set once the bag is known
        self._schedule = ReplaySchedule(rate=settings.playback_rate, fast=self._fast)
        self._wanted = topic_list(self.get_parameter('topics').value)
        self._skip_unknown = settings.skip_unknown_types
        self.add_post_set_parameters_callback(self._apply)

        self._status_pub = self.create_publisher(DiagnosticArray, names.DAQ_STATUS,
                                                 qos_for(names.DAQ_STATUS))
        self._clock_pub = (self.create_publisher(ClockMsg, names.CLOCK, qos_for(names.CLOCK))
                           if self._fast else None)
        # topic -> (publisher, message class, has a header)
        self._publishers_by_topic: dict[str, tuple[object, type, bool]] = {}
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._messages: Iterator | None = None
        self._pending = None
        self.published = 0
        self.total = 0              # messages of the played topics in the bag
        self.played_topics: list[str] = []
        self.skipped_topics: list[tuple[str, str]] = []    # (topic, type not installed)
        self._skipped_before_offset = 0
        self.done = False
        self.error: str | None = None
        self._state = 'waiting for subscribers' if self._wait_for else 'starting'
        self._tick = self._status_timer = None
        # a bag refused (a BagError, as the bag reader raises on a bad file) ends the start:
        # one line from the runner, exit 2; anything else is a bug (exit 1)
        self._prepare()
        self._tick = self.create_timer(TICK_S, self._on_tick, clock=self._steady)
        self._status_timer = self.create_timer(0.5, self._publish_status, clock=self._steady)

    @property
    def loops(self) -> int:
        """Passes completed so far (``loop``)."""
        return self._schedule.loops

    @property
    def rate(self) -> float:
        """The playback speed factor in force."""
        return self._schedule.rate

    # --- parameters -------------------------------------------------------
    def _validate(self, params: list[Parameter]) -> SetParametersResult:
        for p in params:
            if p.name == 'topics':
                if not isinstance(p.value, (str, list, tuple)) or (
                        not isinstance(p.value, str) and not all(isinstance(t, str)
                                                                 for t in p.value)):
                    return SetParametersResult(successful=False, reason=(
                        f'topics: {p.value!r} is not a list of topic names or one string'))
                for t in topic_list(p.value):   # relative names: as the publishers resolve
                    try:
                        resolve_topic_name(t, self.get_name(), self.get_namespace())
                    except ValueError as exc:
                        return SetParametersResult(successful=False, reason=(
                            f'topics: {t!r} is not a valid ROS topic name ({exc})'))
        return SetParametersResult(successful=True)

    def _apply(self, params: list[Parameter]) -> None:
        for p in params:
            if p.name == 'playback_rate':
                # re-anchored at the play position, not beyond the message waiting
                self._schedule.set_rate(p.value, self._steady.now().nanoseconds,
                                        None if self._pending is None else self._pending[2])
            elif p.name == 'loop':
                self._loop = p.value

    # --- set-up -----------------------------------------------------------
    def _reason(self, exc: Exception) -> str:
        if isinstance(exc, (BagError, ValueError, OSError)) and str(self.bag_path) in str(exc):
            return str(exc)
        return f'bag {self.bag_path}: {type(exc).__name__}: {exc}'

    def _prepare(self) -> None:
        if not str(self.bag_path).strip():
            raise BagError('bag_path: not set; give the bag to play: --ros-args -p '
                           'bag_path:=BAG')
        require_complete(self.bag_path, self.get_parameter('accept_partial').value,
                         override='set accept_partial:=true')
        info = bag_info(self.bag_path)
        if not info.message_count:
            raise BagError(f'bag {self.bag_path} has no messages')
        refusal = start_offset_error(self.bag_path, self._offset_ns * 1e-9, info)
        if refusal is not None:
            raise refusal          # one line from the runner (exit 2), not a log line too
        self._schedule.first_ns = info.start_ns + self._offset_ns
        selected, self.skipped_topics = select_topics(
            self.bag_path, info, self._wanted, self._skip_unknown,
            node_name=self.get_name(), namespace=self.get_namespace())
        if self.skipped_topics:
            self.get_logger().warning(
                f'{self.bag_path}: skipping ' + ', '.join(
                    f'{t} ({m}: not installed, {info.topics[t].message_count} messages)'
                    for t, m in self.skipped_topics))
        classes = {}
        # a bag's relative name (``daq/seat/imu``) is the graph topic it names in the root
        # namespace, as an absolute one is
        graph_name = {t: resolve_topic_name(t, self.get_name()) for t in selected}
        for topic in selected:     # check every topic before publishing
            summary = info.topics[topic]
            expected = GRAPH_TOPIC_TYPES.get(graph_name[topic])
            if expected is not None and summary.msgtype != expected:
                raise BagTopicError(f'bag {self.bag_path}: topic {topic} carries '
                                    f'{summary.msgtype}, expected {expected} (the graph\'s type '
                                    f'of {graph_name[topic]})')
            classes[topic] = message_class(summary.msgtype)
        for topic in selected:
            cls = classes[topic]
            summary = info.topics[topic]
            has_header = 'header' in cls.get_fields_and_field_types()
            graph = graph_name[topic] in GRAPH_TOPIC_TYPES
            qos = SIMULATION_CHAIN if graph else publisher_qos(summary.offered_qos)
            # A graph topic goes out under its name in the table (relative: in this node's
            # namespace, as the live graph's would); any other as the bag names it (a
            # relative name resolved in this node's namespace, as `ros2 bag play` does).
            name = names.topic(graph_name[topic]).name if graph else topic
            self._publishers_by_topic[topic] = (self.create_publisher(cls, name, qos), cls,
                                                has_header)
            self.total += summary.message_count
        self.played_topics = selected
        self.get_logger().info(f'replaying {self.bag_path}: {self.total} messages on '
                               f'{", ".join(selected)}'
                               + (' (fast, publishing /clock)' if self._fast else
                                  f' at {self._schedule.rate:g}x'))

    def _open_stream(self) -> None:
        self._messages = iter(read_messages(self.bag_path, self.played_topics))
        self._pending = None
        self._skipped_before_offset = 0

    def _next(self):
        """The next message at or after the start offset, or None at the end."""
        while True:
            try:
                item = next(self._messages, None)
            except BagError:
                raise
            except Exception as exc:    # noqa: BLE001 - rosbags raises many kinds on bad data
                raise BagTruncatedError(
                    f'bag {self.bag_path}: reading failed after '
                    f'{self._schedule.pass_released} messages of '
                    f'pass {self.loops}: {type(exc).__name__}: {exc}') from None
            if item is None or self._schedule.in_play(item[2]):
                return item
            self._skipped_before_offset += 1

    # --- playback ---------------------------------------------------------
    def _on_tick(self) -> None:
        if self.done:
            return
        try:
            self._step()
        except Exception as exc:    # noqa: BLE001 - logged and reported, never raised
            self._fail(self._reason(exc))

    def _step(self) -> None:
        if self._messages is None:
            if self._wait_for and any(pub.get_subscription_count() < self._wait_for
                                      for pub, *_ in self._publishers_by_topic.values()):
                return
            self._state = 'playing'
            self._open_stream()
        if self._pending is None:
            self._pending = self._next()
            if self._pending is None:
                self._end_of_file()
                return
        self._schedule.start_tick(self._steady.now().nanoseconds,
                                  self.get_clock().now().nanoseconds)
        while self._pending is not None:
            topic, _, t_ns, raw = self._pending
            release = self._schedule.take(t_ns)
            if release is None:     # not due yet, or this tick's share is out
                return
            self._publish(topic, release, raw)
            self._pending = self._next()
        self._end_of_file()

    def _publish(self, topic: str, release: Release, raw: bytes) -> None:
        pub, cls, has_header = self._publishers_by_topic[topic]
        if self._fast:
            self._clock_pub.publish(ClockMsg(
                clock=Time(nanoseconds=release.effective_ns).to_msg()))
        if self._restamp and has_header:
            msg = deserialize_message(raw, cls)
            msg.header.stamp = Time(nanoseconds=release.stamp_ns).to_msg()
            raw = serialize_message(msg)
        pub.publish(raw)
        self.published += 1

    def _check_pass(self) -> None:
        """Every message of the played topics went out (the reader raises on a short read;
        this is the node's own count).
        """
        count = self._schedule.pass_released
        played = count + self._skipped_before_offset
        if played != self.total:
            raise BagTruncatedError(
                f'bag {self.bag_path}: pass {self.loops} played {count} messages and '
                f'skipped {self._skipped_before_offset} before the start offset, but the bag '
                f'holds {self.total} on {", ".join(self.played_topics)}: '
                f'{self.total - played} lost')
        if not count:
            raise BagTruncatedError(f'bag {self.bag_path}: no message of '
                                    f'{", ".join(self.played_topics)} at or after the start '
                                    'offset')

    def _end_of_file(self) -> None:
        self._check_pass()
        if self._loop and self._schedule.pass_released:
            self._schedule.next_pass()      # shifted by span + one mean period
            self._open_stream()
            return
        self.done = True
        self._state = 'end of file'
        self.get_logger().info(f'{self.bag_path}: end of file after {self.published} messages')
        self._publish_status()

    def _fail(self, reason: str) -> None:
        self.error = reason
        self.done = True
        self._state = 'error'
        self.get_logger().error(reason)
        self._publish_status()

    # --- status -----------------------------------------------------------
    def _publish_status(self) -> None:
        values = {'bag': str(self.bag_path), 'state': self._state,
                  'published': str(self.published), 'messages_in_bag': str(self.total),
                  'topics': ','.join(self.played_topics),
                  'skipped_topics': ','.join(t for t, _ in self.skipped_topics),
                  'loops': str(self.loops),
                  'progress': f'{min(self._schedule.pass_released / self.total, 1.0):.4f}'
                              if self.total else '0',
                  'end_of_file': str(self._state == 'end of file').lower()}
        status = diagnostic_status(
            self.get_name(), self.get_fully_qualified_name(),
            DiagnosticStatus.ERROR if self.error else DiagnosticStatus.OK,
            f'error: {self.error}' if self.error else self._state, values)
        self._status_pub.publish(diagnostic_array(self.get_clock().now().nanoseconds, [status]))

    def close(self) -> None:
        for timer in (self._tick, self._status_timer):
            if timer is not None:
                timer.cancel()
        if self._messages is not None and hasattr(self._messages, 'close'):
            self._messages.close()
        self._messages = None

    def destroy_node(self) -> None:
        self.close()
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    from afv_interfaces.runner import run_node
    return run_node(DaqReplayNode, args, until=lambda node: node.done, linger_s=5.0,
                    exit_code=lambda node: 1 if node.error else 0)


if __name__ == '__main__':
    sys.exit(main())
