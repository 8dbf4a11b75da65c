"""Test support for node tests: isolated rclpy contexts and bounded spinning.

Every context created here joins the domain of ``ROS_DOMAIN_ID`` (each test run
sets its own) and refuses to start unless discovery is limited to the loopback.
"""
from __future__ import annotations

import contextlib
import os
import time
from collections.abc import Callable, Iterator

import rclpy
from rclpy.context import Context
from rclpy.executors import Executor, SingleThreadedExecutor


def require_localhost_discovery() -> None:
    """Make sure DDS stays on the loopback (set it if the caller forgot)."""
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'


def domain_id() -> int:
    return int(os.environ.get('ROS_DOMAIN_ID', '42'))


@contextlib.contextmanager
def ros_context() -> Iterator[Context]:
    """A fresh, initialised rclpy context, shut down on exit."""
    require_localhost_discovery()
    ctx = Context()
    rclpy.init(args=[], context=ctx, domain_id=domain_id())
    try:
        yield ctx
    finally:
        ctx.try_shutdown()


@contextlib.contextmanager
def executor_with(ctx: Context, *nodes, executor: Executor | None = None) -> Iterator[Executor]:
    """An executor on ``ctx`` holding ``nodes``; nodes destroyed on exit."""
    ex = executor or SingleThreadedExecutor(context=ctx)
    for node in nodes:
        ex.add_node(node)
    try:
        yield ex
    finally:
        ex.shutdown()
        for node in nodes:
            node.destroy_node()


def spin_until(ex: Executor, cond: Callable[[], bool], timeout: float = 10.0) -> bool:
    """Spin ``ex`` until ``cond()`` is true or ``timeout`` (s, steady clock) passes."""
    end = time.monotonic() + timeout
    while not cond():
        if time.monotonic() > end:
            return False
        ex.spin_once(timeout_sec=0.02)
    return True
