"""Live view: serves the graph's topics to the Foxglove app (``live_view``; ``ride --live``).

A Foxglove WebSocket server (:class:`afv_ride.live.LiveServer`, subprotocol
``foxglove.sdk.v1``, on ``host``:``port``, 127.0.0.1:8765 by default) with one channel per
topic of the graph: the node discovers topics like the recorder (every
``discovery_period_s``), advertises each with its ``ros2msg`` definition, and subscribes to a
topic raw, with a QoS every publisher matches, once a viewer subscribes to its channel: the
messages go out as they came off the wire (CDR), so the app decodes them itself. Until then
a topic costs the graph nothing; a viewer that stalls or leaves costs the graph nothing
either (the server drops what a client does not read). /clock, when the graph has one, sets
the viewer's time (the ``time`` capability), else the wall clock does (real-time stamps are
on it).

Parameters: ``host`` (127.0.0.1; another address serves the network), ``port`` (8765; 0 =
any free port, logged), ``topics`` (names; empty = every topic except /parameter_events),
``discovery_period_s``, ``message_backlog`` (messages queued per client before the oldest
is dropped). Logs ``serving ws://HOST:PORT`` once it listens. Ctrl-C/SIGTERM stop it; the
server is stopped before the context (``afv_interfaces.runner.run_node``).
"""
from __future__ import annotations

import sys
import time
from collections.abc import Iterable
from dataclasses import dataclass

from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile

from afv_interfaces import names
from afv_interfaces.ros_parameters import check_update, current, declare
from afv_interfaces.specs import Settings, setting
from afv_ride.live import (
    DEFAULT_HOST,
    DEFAULT_PORT,
    LiveClock,
    LiveServer,
    LiveViewError,
    clock_ns_from_cdr,
    is_loopback,
)
from afv_ride.nodes.recorder_node import RecorderNode, compatible_qos, message_class

IGNORED_TOPICS = frozenset({'/parameter_events'})
#: Messages a live subscription queues in the executor: a viewer needs no more, and
#: KEEP_LAST drops the oldest instead of holding anything back.
SUBSCRIPTION_DEPTH = 1000
#: Steady period of the housekeeping: subscribe what viewers asked for, send the wall time.
HOUSEKEEPING_PERIOD_S = 0.05
#: A topic no viewer has wanted for this long (steady s) is unsubscribed: a viewer that left
#: leaves no work behind (the grace spares a viewer that re-subscribes at once).
UNSUBSCRIBE_AFTER_S = 2.0
#: Stands for the subscription of a topic taken from the recorder (:meth:`take_from`).
TAPPED = 'tapped from the recorder'


def live_qos(offered: list[QoSProfile]) -> QoSProfile:
    """What the recorder subscribes with (matches every publisher; latched stays latched),
    with a viewer's queue depth.
    """
    qos = compatible_qos(offered)
    qos.depth = SUBSCRIPTION_DEPTH
    return qos


@dataclass(frozen=True)
class LiveViewSettings(Settings):
    """The live view's parameters (all but ``topics`` set at start only)."""

    host: str = setting(DEFAULT_HOST, 'Address the WebSocket server listens on (127.0.0.1: this '
                        'machine only; 0.0.0.0: every interface)', read_only=True)
    port: int = setting(DEFAULT_PORT, 'TCP port of the WebSocket server (0: any free port)',
                        minimum=0, maximum=65535, read_only=True)
    topics: tuple[str, ...] = setting((), 'Topics to serve; empty = every topic discovered. '
                                      'New names are picked up at the next discovery.')
    discovery_period_s: float = setting(0.5, 'Period of topic discovery', unit='s',
                                        minimum=0.01, maximum=60.0, read_only=True)
    message_backlog: int = setting(1024, 'Messages queued per viewer before the oldest is '
                                   'dropped', minimum=1, maximum=1_000_000, read_only=True)


class LiveViewNode(Node):
    """Serves the graph's topics; ``server``: an already started :class:`LiveServer` (the
    composed graph's, which its caller stops), else one is started from the parameters and
    stopped by :meth:`close`.
    """

    executable = 'live_view'

    def __init__(self, server: LiveServer | None = None, **kwargs) -> None:
        super().__init__(names.NODE_LIVE_VIEW, **kwargs)
        self.add_on_set_parameters_callback(self._validate)
        self._settings = declare(self, LiveViewSettings)
        self._wanted = set(self._settings.topics)
        self.add_post_set_parameters_callback(self._apply)
        self._owns_server = server is None
        if server is None:
            server = LiveServer(self._settings.host, self._settings.port, option='port',
                                message_backlog_size=self._settings.message_backlog)
        self.server = server
        self.live_clock = LiveClock()
        self._served: dict[str, str] = {}          # advertised topic -> type
        self._live_subs: dict[str, object] = {}
        self._unwanted_since: dict[str, float] = {}
        self._failed: set[str] = set()
        self._recorder = None
        self._tappable: frozenset[str] = frozenset()
        self._tapped: dict[str, object] = {}      # topic -> channel, fed by the recorder
        #: Messages handed to the server per topic (while a viewer was subscribed).
        self.forwarded: dict[str, int] = {}
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        try:
            # Housekeeping on the steady clock: with use_sim_time the node clock may stand.
            self._discovery_timer = self.create_timer(
                self._settings.discovery_period_s, self.discover, clock=steady)
            self._housekeeping_timer = self.create_timer(HOUSEKEEPING_PERIOD_S,
                                                         self._housekeeping, clock=steady)
        except BaseException:
            self.close()
            raise
        where = '' if is_loopback(server.host) else ' (reachable from the network)'
        self.get_logger().info(f'serving {server.url}{where}: connect Foxglove or Lichtblick '
                               '(Open connection > Foxglove WebSocket)')

    def _validate(self, params: list[Parameter]) -> SetParametersResult:
        return check_update(self, LiveViewSettings, params)

    def _apply(self, params: list[Parameter]) -> None:
        self._settings = current(self, LiveViewSettings)
        self._wanted = set(self._settings.topics)

    # --- discovery, subscriptions ----------------------------------------------------------
    def discover(self) -> None:
        """Advertise every new topic (and follow /clock for the time axis)."""
        if not self.context.ok():
            return
        recorded = set() if self._recorder is None else set(self._recorder.recorded_topics)
        for topic, types in self.get_topic_names_and_types():
            if topic in self._served or topic in self._failed:
                continue
            if topic in self._tappable and topic not in recorded:
                continue        # the recorder will record it: serve it from there, soon
            if (self._wanted and topic not in self._wanted) or topic in IGNORED_TOPICS:
                continue
            if len(types) != 1:
                self._failed.add(topic)
                self.get_logger().error(f'not serving {topic}: several types {types}')
                continue
            if not self.get_publishers_info_by_topic(topic):
                continue        # only subscribers so far: no offered QoS to match yet
            try:
                message_class(types[0])
                self.server.advertise(topic, types[0])
            except (LiveViewError, ValueError) as exc:
                self._failed.add(topic)
                self.get_logger().error(f'not serving {topic}: {exc}')
                continue
            self._served[topic] = types[0]
            if topic == names.CLOCK:
                self._subscribe(topic)     # the time axis, with or without a viewer

    def take_from(self, recorder: RecorderNode, recorded_topics: Iterable[str]) -> None:
        """Forward what ``recorder`` (in the same executor) receives on ``recorded_topics``
        (what it is told to record) instead of subscribing to them a second time: one
        delivery per message, not two.
        """
        self._recorder = recorder
        self._tappable = frozenset(recorded_topics)
        recorder.tap = self._on_recorded

    def _on_recorded(self, topic: str, data: bytes) -> None:
        channel = self._tapped.get(topic)
        if channel is None:
            return
        if topic == names.CLOCK:
            self._on_clock(channel, data)
        elif channel.has_sinks():
            channel.log(data, log_time=self.live_clock.graph_ns)
            self.forwarded[topic] += 1

    def _subscribe(self, topic: str) -> None:
        channel = self.server.advertise(topic, self._served[topic])
        self.forwarded.setdefault(topic, 0)
        if self._recorder is not None and topic in self._recorder.recorded_topics:
            self._tapped[topic] = channel
            self._live_subs[topic] = TAPPED
            self.get_logger().info(f'serving {topic} ({self._served[topic]}, as recorded)')
            return
        offered = [p.qos_profile for p in self.get_publishers_info_by_topic(topic)]
        if topic == names.CLOCK:
            callback = self._clock_callback(channel)
        else:
            callback = self._forward_callback(topic, channel)
        self._live_subs[topic] = self.create_subscription(
            message_class(self._served[topic]), topic, callback, live_qos(offered), raw=True)
        self.get_logger().info(f'serving {topic} ({self._served[topic]})')

    def _forward_callback(self, topic: str, channel):
        clock, forwarded = self.live_clock, self.forwarded

        def forward(data: bytes) -> None:
            # The SDK queues per client and never blocks; no viewer: it returns at once.
            if channel.has_sinks():
                channel.log(data, log_time=clock.graph_ns)
                forwarded[topic] += 1
        return forward

    def _clock_callback(self, channel):
        return lambda data: self._on_clock(channel, data)

    def _on_clock(self, channel, data: bytes) -> None:
        try:
            due = self.live_clock.on_clock(clock_ns_from_cdr(data))
        except ValueError as exc:
            self.get_logger().warning(f'{names.CLOCK}: {exc}', throttle_duration_sec=5.0)
            return
        if channel.has_sinks():
            channel.log(data, log_time=self.live_clock.graph_ns)
            self.forwarded[names.CLOCK] += 1
        if due is not None:
            self.server.broadcast_time(due)

    def _housekeeping(self) -> None:
        wanted = self.server.subscribed_topics()
        for topic in wanted - set(self._live_subs):
            if topic in self._served:
                self._subscribe(topic)
        now = time.monotonic()
        for topic in set(self._live_subs) - wanted - {names.CLOCK}:
            since = self._unwanted_since.setdefault(topic, now)
            if now - since >= UNSUBSCRIBE_AFTER_S:
                subscription = self._live_subs.pop(topic)
                if subscription is TAPPED:
                    del self._tapped[topic]
                else:
                    self.destroy_subscription(subscription)
                del self._unwanted_since[topic]
                self.get_logger().info(f'no viewer for {topic}: unsubscribed')
        for topic in wanted:
            self._unwanted_since.pop(topic, None)
        due = self.live_clock.tick()
        if due is not None:
            self.server.broadcast_time(due)

    # --- state -----------------------------------------------------------------------------
    def viewer_ready(self) -> bool:
        """A viewer is subscribed, and every topic it asked for is subscribed here and matched
        with its publishers (nothing it wants from now on is lost on the ROS side).
        """
        wanted = self.server.subscribed_topics() & set(self._served)
        return bool(wanted) and all(
            topic in self._live_subs and (self._live_subs[topic] is TAPPED
                                          or self._live_subs[topic].get_publisher_count())
            for topic in wanted)

    def close(self) -> None:
        """Stop serving (idempotent); the server too if this node started it."""
        server, self._owns_server = (self.server if self._owns_server else None), False
        if server is not None:
            server.stop()

    def destroy_node(self) -> None:
        self.close()
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    from afv_interfaces.runner import events_executor, run_node
    # The EventsExecutor: several times the message rate of the SingleThreadedExecutor.
    return run_node(LiveViewNode, args, executor=events_executor)


if __name__ == '__main__':
    sys.exit(main())
