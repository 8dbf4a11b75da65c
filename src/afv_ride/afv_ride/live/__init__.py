"""Live view: the running graph served to the Foxglove app over the Foxglove WebSocket
protocol (foxglove-sdk), the ROS 2 messages as they are on the wire.

Core (no rclpy): :mod:`~afv_ride.live.server` (the server and its channels),
:mod:`~afv_ride.live.schemas` (``ros2msg`` definitions), :mod:`~afv_ride.live.clock` (the
time axis). The ROS side is :mod:`afv_ride.nodes.live_view_node` (``live_view``, and the
``afv-ride ride --live`` bridge).
"""
from afv_ride.live.clock import LiveClock, clock_ns_from_cdr
from afv_ride.live.errors import LiveViewError
from afv_ride.live.schemas import message_definition
from afv_ride.live.server import DEFAULT_HOST, DEFAULT_PORT, SUBPROTOCOL, LiveServer, is_loopback

__all__ = ['DEFAULT_HOST', 'DEFAULT_PORT', 'SUBPROTOCOL', 'LiveClock', 'LiveServer',
           'LiveViewError', 'clock_ns_from_cdr', 'is_loopback', 'message_definition']
