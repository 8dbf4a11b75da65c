"""A small Foxglove WebSocket protocol client, for tests and benchmarks (``websockets``).

It speaks what a viewer speaks: the ``foxglove.sdk.v1`` subprotocol, JSON text frames
(``serverInfo``, ``advertise``, ``unadvertise`` in; ``subscribe`` out) and binary frames
(opcode 1 message data: subscription id u32, receive time u64, payload; opcode 2 time: u64),
little-endian. Every wait has a deadline and returns what it got.
"""
from __future__ import annotations

import json
import socket
import struct
import threading
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

from websockets.exceptions import ConnectionClosed
from websockets.sync.client import ClientConnection, connect

from afv_ride.live.server import SUBPROTOCOL

OP_MESSAGE_DATA = 1
OP_TIME = 2


@dataclass
class Received:
    """What a client has read so far."""

    server_info: dict | None = None
    channels: dict[str, dict] = field(default_factory=dict)          # topic -> advertised
    unadvertised: set[int] = field(default_factory=set)             # channel ids withdrawn
    messages: dict[str, list[tuple[int, bytes]]] = field(default_factory=dict)  # (time, data)
    times: list[int] = field(default_factory=list)
    closed: bool = False


class FoxgloveTestClient:
    """One connection to a live view server at ``url``.

    ``receive_buffer_bytes`` shrinks the socket's receive buffer (a client that does not read
    then stalls the server's writes sooner).
    """

    def __init__(self, url: str, receive_buffer_bytes: int | None = None,
                 timeout: float = 10.0) -> None:
        host, port = url.removeprefix('ws://').rsplit(':', 1)
        sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        if receive_buffer_bytes is not None:
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, receive_buffer_bytes)
        sock.settimeout(timeout)
        sock.connect((host.strip('[]'), int(port)))
        # legacy=True: the connection is closed by close(), not by a with block
        self.ws: ClientConnection = connect(url, sock=sock, subprotocols=[SUBPROTOCOL],
                                            open_timeout=timeout, max_size=None, legacy=True)
        self.got = Received()
        self._lock = threading.Lock()
        self._subscriptions: dict[int, str] = {}
        self._next_id = 1
        self._reader: threading.Thread | None = None

    # --- reading --------------------------------------------------------------------------
    def _handle(self, frame: str | bytes) -> None:
        if isinstance(frame, str):
            message = json.loads(frame)
            op = message.get('op')
            with self._lock:
                if op == 'serverInfo':
                    self.got.server_info = message
                elif op == 'advertise':
                    for channel in message['channels']:
                        self.got.channels[channel['topic']] = channel
                elif op == 'unadvertise':       # kept in channels: what was served
                    self.got.unadvertised.update(message['channelIds'])
            return
        if frame[0] == OP_MESSAGE_DATA:
            subscription, log_time = struct.unpack_from('<IQ', frame, 1)
            with self._lock:
                topic = self._subscriptions.get(subscription)
                if topic is not None:
                    self.got.messages.setdefault(topic, []).append((log_time, bytes(frame[13:])))
        elif frame[0] == OP_TIME:
            with self._lock:
                self.got.times.append(struct.unpack_from('<Q', frame, 1)[0])

    def read_until(self, done: Callable[[Received], bool], timeout: float) -> bool:
        """Read frames until ``done(received)`` or the deadline or the server closes."""
        end = time.monotonic() + timeout
        while True:
            with self._lock:
                if done(self.got):
                    return True
            left = end - time.monotonic()
            if left <= 0 or self.got.closed:
                return False
            try:
                self._handle(self.ws.recv(timeout=min(left, 0.2)))
            except TimeoutError:
                continue
            except ConnectionClosed:
                self.got.closed = True

    def wait_for_channels(self, topics: Iterable[str], timeout: float = 10.0) -> bool:
        wanted = set(topics)
        return self.read_until(lambda got: wanted <= set(got.channels), timeout)

    def read_in_background(self) -> None:
        """Keep reading (a thread) until the server closes the connection."""
        def loop() -> None:
            while not self.got.closed:
                self.read_until(lambda got: False, 1.0)
        self._reader = threading.Thread(target=loop, daemon=True)
        self._reader.start()

    def wait_closed(self, timeout: float) -> bool:
        """True once the server has closed the connection (read in the background)."""
        if self._reader is not None:
            self._reader.join(timeout)
        return self.got.closed

    def messages(self, topic: str) -> list[tuple[int, bytes]]:
        with self._lock:
            return list(self.got.messages.get(topic, []))

    # --- writing --------------------------------------------------------------------------
    def subscribe(self, topics: Iterable[str]) -> None:
        """Subscribe to advertised ``topics`` (KeyError for one not advertised)."""
        subscriptions = []
        with self._lock:
            for topic in topics:
                channel = self.got.channels[topic]
                self._subscriptions[self._next_id] = topic
                subscriptions.append({'id': self._next_id, 'channelId': channel['id']})
                self._next_id += 1
        self.ws.send(json.dumps({'op': 'subscribe', 'subscriptions': subscriptions}))

    def close(self) -> None:
        self.ws.close()
        if self._reader is not None:
            self._reader.join(5.0)

    def __enter__(self) -> FoxgloveTestClient:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
