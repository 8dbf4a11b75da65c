"""The Foxglove WebSocket server of the live view (foxglove-sdk).

One channel per ROS topic, carrying the messages as they are on the wire: ``cdr`` message
encoding, ``ros2msg`` schema named by the ROS type (``sensor_msgs/msg/Imu``), payload = the
serialized bytes with their 4-byte CDR header, so the Foxglove app decodes them without a
plug-in. The server speaks the Foxglove WebSocket protocol with the subprotocol
``foxglove.sdk.v1`` and advertises the ``time`` capability (:mod:`afv_ride.live.clock`).

Never in the way of the graph: ``Channel.log`` hands the bytes to the SDK, which
queues them per client (``message_backlog_size`` messages, default 1024) and drops the oldest
when a client does not keep up; the socket is written by the SDK's own threads. A client
whose control messages (advertisements, time) fill the same number is disconnected. So a
slow, stalled or vanished viewer loses messages, and the graph loses nothing. Each server
has its own ``foxglove.Context``: channels of one server are not sent to another.
"""
from __future__ import annotations

import ipaddress
import threading

import foxglove
from foxglove import Channel, Schema
from foxglove.websocket import Capability

from afv_ride.live.errors import LiveViewError
from afv_ride.live.schemas import MESSAGE_ENCODING, SCHEMA_ENCODING, message_definition

DEFAULT_HOST = '127.0.0.1'
DEFAULT_PORT = 8765
SUBPROTOCOL = 'foxglove.sdk.v1'


def is_loopback(host: str) -> bool:
    """True for a loopback address or ``localhost`` (a bind reachable from this machine only)."""
    if host == 'localhost':
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


class _Subscriptions:
    """The server listener: which client is subscribed to which topic (called from the SDK's
    threads, read from the executor's).
    """

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._clients: dict[str, set[int]] = {}

    def on_subscribe(self, client, channel) -> None:
        with self._lock:
            self._clients.setdefault(channel.topic, set()).add(client.id)

    def on_unsubscribe(self, client, channel) -> None:
        with self._lock:
            self._clients.get(channel.topic, set()).discard(client.id)

    def topics(self) -> set[str]:
        with self._lock:
            return {topic for topic, clients in self._clients.items() if clients}


class LiveServer:
    """A Foxglove WebSocket server on ``host:port`` (port 0: a free one, see :attr:`port`).

    ``option`` names the setting in the errors (``--live-port``, ``port``). Raises
    :class:`LiveViewError` when it cannot listen there. Stop it with :meth:`stop` (or use it
    as a context manager).
    """

    def __init__(self, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT, *,
                 name: str = 'afv-ride live view', message_backlog_size: int | None = None,
                 option: str = '--live-port') -> None:
        if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
            raise LiveViewError(f'{option}: expected a TCP port 0..65535 (0: any free port), '
                                f'got {port!r}')
        if message_backlog_size is not None and message_backlog_size < 1:
            raise LiveViewError(f'message backlog: expected >= 1 message, got '
                                f'{message_backlog_size}')
        self.host = host
        self._context = foxglove.Context()
        self._subscriptions = _Subscriptions()
        self._channels: dict[str, Channel] = {}
        try:
            self._server = foxglove.start_server(
                name=name, host=host, port=port, capabilities=[Capability.Time],
                server_listener=self._subscriptions, context=self._context,
                message_backlog_size=message_backlog_size)
        except (RuntimeError, OverflowError) as exc:
            reason = str(exc).removeprefix('FoxgloveError: ')
            raise LiveViewError(f'{option} {port}: cannot serve the live view on {host}:{port} '
                                f'({reason}); give another port, or 0 for any free one'
                                ) from None
        self.port = self._server.port
        self._stopped = False

    @property
    def url(self) -> str:
        host = f'[{self.host}]' if ':' in self.host else self.host
        return f'ws://{host}:{self.port}'

    def advertise(self, topic: str, msgtype: str) -> Channel:
        """The channel of ``topic`` (created and advertised to every client the first time);
        :class:`LiveViewError` if ``msgtype`` has no known definition.
        """
        channel = self._channels.get(topic)
        if channel is None:
            schema = Schema(name=msgtype, encoding=SCHEMA_ENCODING,
                            data=message_definition(msgtype).encode())
            channel = Channel(topic, message_encoding=MESSAGE_ENCODING, schema=schema,
                              context=self._context)
            self._channels[topic] = channel
        return channel

    @property
    def topics(self) -> list[str]:
        """Topics advertised so far."""
        return sorted(self._channels)

    def subscribed_topics(self) -> set[str]:
        """Topics at least one client is subscribed to now."""
        return self._subscriptions.topics()

    def broadcast_time(self, time_ns: int) -> None:
        """Tell every client the graph's current time (ns; the ``time`` capability)."""
        if not self._stopped:
            self._server.broadcast_time(int(time_ns))

    def stop(self) -> None:
        """Close every client connection and stop listening (idempotent)."""
        if self._stopped:
            return
        self._stopped = True
        for channel in self._channels.values():
            channel.close()
        self._server.stop()

    def __enter__(self) -> LiveServer:
        return self

    def __exit__(self, *exc) -> None:
        self.stop()
