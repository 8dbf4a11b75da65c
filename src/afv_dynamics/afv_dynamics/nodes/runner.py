"""One ``main()`` shape for every node of the project (Jazzy style).

DDS stays on the loopback: ``ROS_AUTOMATIC_DISCOVERY_RANGE`` is forced to LOCALHOST
before rclpy starts, whatever the caller's environment.
"""
from __future__ import annotations

import os
from collections.abc import Callable

import rclpy
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node


def localhost_only() -> None:
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'


def run_node(factory: Callable[[], Node], args: list[str] | None = None,
             executor: Callable[[], Executor] = SingleThreadedExecutor,
             until: Callable[[Node], bool] | None = None) -> int:
    """Init rclpy, build the node, spin until Ctrl-C (or ``until(node)``), clean up."""
    localhost_only()
    rclpy.init(args=args)
    node = None
    try:
        node = factory()
        ex = executor()
        ex.add_node(node)
        while rclpy.ok() and not (until is not None and until(node)):
            ex.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            close = getattr(node, 'close', None)
            if callable(close):
                close()
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
