"""DAQ replay: plays a recording bag (e.g. from ``afv-ride daq import``) into the graph.

Timing: the bag's record (log) times, at ``rate`` x real time on a steady timer;
or, with ``fast``, as fast as possible on simulation time: the node then publishes
``/clock`` (``topics.CLOCK_QOS``) with the bag time of each message and is the
graph's clock owner (run the other nodes with ``use_sim_time``; this node itself
must not). ``start_offset_s`` skips the first seconds, ``loop`` starts again at the
end. Without ``restamp`` the serialized messages go out unchanged
(``Publisher.publish(bytes)``); with it each message is deserialized, its
``header.stamp`` set to the current time (node clock; in ``fast`` mode the /clock
value) and serialized again.

Status: ``diagnostic_msgs/DiagnosticArray`` on ``topics.DAQ_STATUS`` (progress,
end of file; ERROR with the reason for a missing, truncated or wrong bag). Errors
are logged and reported, never raised out of the executor. ``done`` is true at
the end (without ``loop``) or after an error.
"""
from __future__ import annotations

import sys
from collections.abc import Iterator

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.serialization import deserialize_message, serialize_message
from rclpy.time import Time
from rosgraph_msgs.msg import Clock as ClockMsg

from afv_dynamics import topics
from afv_ride.bags import BagError, bag_info, read_messages
from afv_ride.nodes.recorder_node import message_class

TICK_S = 0.002              # steady timer period
FAST_BATCH = 200            # messages per tick in fast mode
REALTIME_MAX_PER_TICK = 5000


class DaqReplayNode(Node):
    def __init__(self, **kwargs) -> None:
        super().__init__('daq_replay', **kwargs)
        self.add_on_set_parameters_callback(self._validate)
        self.declare_parameter('bag_path', '', ParameterDescriptor(
            description='Bag directory to play', read_only=True))
        self.declare_parameter('rate', 1.0, ParameterDescriptor(
            description='Playback speed factor (1 = original timing); ignored with fast',
            floating_point_range=[FloatingPointRange(from_value=0.01, to_value=1000.0)]))
        self.declare_parameter('fast', False, ParameterDescriptor(
            description='As fast as possible on simulation time; publishes /clock',
            read_only=True))
        self.declare_parameter('start_offset_s', 0.0, ParameterDescriptor(
            description='Skip this much of the bag from its first message [s]', read_only=True,
            floating_point_range=[FloatingPointRange(from_value=0.0, to_value=1e9)]))
        self.declare_parameter('loop', False, ParameterDescriptor(
            description='Start again at the end of the bag'))
        self.declare_parameter('restamp', False, ParameterDescriptor(
            description='Set header.stamp to the current (graph) time instead of the recorded one',
            read_only=True))
        self.declare_parameter('wait_for_subscribers', 0, ParameterDescriptor(
            description='Start only when every replayed topic has this many subscribers',
            read_only=True, integer_range=[IntegerRange(from_value=0, to_value=100)]))
        get = lambda name: self.get_parameter(name).value  # noqa: E731
        self.bag_path = get('bag_path')
        self._fast, self._restamp = get('fast'), get('restamp')
        self._offset_ns = int(round(get('start_offset_s') * 1e9))
        self._wait_for = get('wait_for_subscribers')
        self._rate, self._loop = get('rate'), get('loop')
        self.add_post_set_parameters_callback(self._apply)

        self._status_pub = self.create_publisher(DiagnosticArray, topics.DAQ_STATUS, topics.STATUS)
        self._clock_pub = (self.create_publisher(ClockMsg, topics.CLOCK, topics.CLOCK_QOS)
                           if self._fast else None)
        self._publishers_by_topic: dict[str, tuple[object, type]] = {}
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._messages: Iterator | None = None
        self._pending = None
        self._first_ns = 0
        self._play_start_steady_ns: int | None = None
        self._play_base_ns = 0
        self.published = 0
        self.total = 0
        self.loops = 0
        self.done = False
        self.error: str | None = None
        self._state = 'waiting for subscribers' if self._wait_for else 'starting'
        self._tick = self._status_timer = None
        try:
            self._prepare()
        except (BagError, ValueError, OSError) as exc:
            self._fail(str(exc))
            return
        self._tick = self.create_timer(TICK_S, self._on_tick, clock=self._steady)
        self._status_timer = self.create_timer(0.5, self._publish_status, clock=self._steady)

    # --- parameters -------------------------------------------------------
    def _validate(self, params: list[Parameter]) -> SetParametersResult:
        for p in params:
            if p.name == 'bag_path' and not str(p.value).strip():
                return SetParametersResult(successful=False, reason='bag_path is empty')
        return SetParametersResult(successful=True)

    def _apply(self, params: list[Parameter]) -> None:
        for p in params:
            if p.name == 'rate':
                self._rate = p.value
                self._rebase()
            elif p.name == 'loop':
                self._loop = p.value

    # --- set-up -----------------------------------------------------------
    def _prepare(self) -> None:
        if not self.bag_path:
            raise BagError('bag_path is not set')
        info = bag_info(self.bag_path)
        if not info.message_count:
            raise BagError(f'bag {self.bag_path} has no messages')
        self._first_ns = info.start_ns + self._offset_ns
        for topic, summary in info.topics.items():
            try:
                cls = message_class(summary.msgtype)
            except ValueError as exc:
                raise BagError(f'bag {self.bag_path}: topic {topic}: {exc}') from None
            self._publishers_by_topic[topic] = (
                self.create_publisher(cls, topic, topics.SIMULATION_CHAIN), cls)
            self.total += summary.message_count
        self.get_logger().info(f'replaying {self.bag_path}: {info.message_count} messages on '
                               f'{", ".join(info.topics)}'
                               + (' (fast, publishing /clock)' if self._fast else
                                  f' at {self._rate:g}x'))

    def _open_stream(self) -> None:
        self._messages = iter(read_messages(self.bag_path))
        self._pending = None
        self._play_start_steady_ns = None

    def _next(self):
        """The next message at or after the start offset, or None at the end."""
        while True:
            item = next(self._messages, None)
            if item is None or item[2] >= self._first_ns:
                return item

    def _rebase(self) -> None:
        if self._play_start_steady_ns is not None and self._pending is not None:
            self._play_start_steady_ns = None   # restart the timing from the pending message

    # --- playback ---------------------------------------------------------
    def _on_tick(self) -> None:
        if self.done:
            return
        try:
            self._step()
        except (BagError, ValueError, OSError) as exc:
            self._fail(str(exc))

    def _step(self) -> None:
        if self._messages is None:
            if self._wait_for and any(pub.get_subscription_count() < self._wait_for
                                      for pub, _ in self._publishers_by_topic.values()):
                return
            self._state = 'playing'
            self._open_stream()
        if self._pending is None:
            self._pending = self._next()
            if self._pending is None:
                self._end_of_file()
                return
        now = self._steady.now().nanoseconds
        if self._play_start_steady_ns is None:
            self._play_start_steady_ns = now
            self._play_base_ns = self._pending[2]
        budget = FAST_BATCH if self._fast else REALTIME_MAX_PER_TICK
        while self._pending is not None and budget > 0:
            topic, _, t_ns, raw = self._pending
            if not self._fast:
                due = self._play_start_steady_ns + (t_ns - self._play_base_ns) / self._rate
                if due > now:
                    return
            self._publish(topic, t_ns, raw)
            budget -= 1
            self._pending = self._next()
        if self._pending is None:
            self._end_of_file()

    def _publish(self, topic: str, t_ns: int, raw: bytes) -> None:
        pub, cls = self._publishers_by_topic[topic]
        if self._fast:
            self._clock_pub.publish(ClockMsg(clock=Time(nanoseconds=t_ns).to_msg()))
        if self._restamp:
            msg = deserialize_message(raw, cls)
            if hasattr(msg, 'header'):
                stamp_ns = t_ns if self._fast else self.get_clock().now().nanoseconds
                msg.header.stamp = Time(nanoseconds=stamp_ns).to_msg()
                raw = serialize_message(msg)
        pub.publish(raw)
        self.published += 1

    def _end_of_file(self) -> None:
        if self._loop:
            self.loops += 1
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
        status = DiagnosticStatus(
            level=DiagnosticStatus.ERROR if self.error else DiagnosticStatus.OK,
            name='daq_replay', hardware_id=str(self.bag_path),
            message=f'error: {self.error}' if self.error else self._state)
        per_loop = self.published - self.loops * self.total if self.total else 0
        values = {'bag': str(self.bag_path), 'state': self._state,
                  'published': str(self.published), 'messages_in_bag': str(self.total),
                  'loops': str(self.loops),
                  'progress': f'{per_loop / self.total:.4f}' if self.total else '0',
                  'end_of_file': str(self._state == 'end of file').lower()}
        status.values = [KeyValue(key=k, value=v) for k, v in values.items()]
        array = DiagnosticArray(status=[status])
        array.header.stamp = self.get_clock().now().to_msg()
        self._status_pub.publish(array)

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


def main(args: list[str] | None = None) -> None:
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from afv_dynamics.nodes.runner import node_cli
    args = node_cli(args, __doc__, 'daq_replay_node')
    rclpy.init(args=args)
    node = None
    try:
        node = DaqReplayNode()
        while rclpy.ok() and not node.done:
            rclpy.spin_once(node, timeout_sec=0.1)
        if node.done:
            for _ in range(5):      # let the last status go out
                rclpy.spin_once(node, timeout_sec=0.05)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        code = 1 if node is not None and node.error else 0
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    sys.exit(code)


if __name__ == '__main__':
    main()
