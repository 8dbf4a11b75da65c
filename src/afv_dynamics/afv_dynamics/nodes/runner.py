"""One ``main()`` shape for every node of the project (Jazzy style).

DDS stays on the loopback: ``ROS_AUTOMATIC_DISCOVERY_RANGE`` is forced to LOCALHOST
before rclpy starts, whatever the caller's environment.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Callable

import rclpy
from rclpy.exceptions import (InvalidParameterTypeException, InvalidParameterValueException,
                              ParameterException)
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node


def localhost_only() -> None:
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'


def node_cli(args: list[str] | None, description: str | None, prog: str) -> list[str]:
    """Command line of a node executable: ``--help`` explains it, ROS args pass through.

    Returns the argv to hand to ``rclpy.init`` (and forces LOCALHOST discovery).
    """
    from rclpy.utilities import remove_ros_args
    localhost_only()
    argv = list(sys.argv if args is None else args)
    parser = argparse.ArgumentParser(
        prog=prog, description=description, formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog='Parameters are set the ROS way: --ros-args -p NAME:=VALUE [-p ...] or '
               '--params-file FILE.yaml. DDS discovery stays on the loopback.')
    parser.parse_args(remove_ros_args(args=argv)[1:])
    return argv


def run_node(factory: Callable[[], Node], args: list[str] | None = None,
             executor: Callable[[], Executor] = SingleThreadedExecutor,
             until: Callable[[Node], bool] | None = None, linger_s: float = 0.0,
             exit_code: Callable[[Node], int] | None = None) -> int:
    """Init rclpy, build the node, spin until Ctrl-C (or ``until(node)``), clean up.

    A node that cannot start (a parameter refused at declaration, a bad file) prints one
    line naming the reason and returns 2, without a traceback. After ``until`` is met the
    node keeps spinning ``linger_s`` seconds so that its last reliable messages get out.
    ``exit_code(node)`` gives the status of a run that ended by itself (default 0).
    """
    prog = getattr(factory, 'executable', factory.__name__)
    args = node_cli(args, getattr(sys.modules.get(factory.__module__), '__doc__', None), prog)
    rclpy.init(args=args)
    node = None
    status = 0
    ex = None
    try:
        node = factory()
        ex = executor()
        ex.add_node(node)
        while rclpy.ok() and not (until is not None and until(node)):
            ex.spin_once(timeout_sec=0.1)
        if rclpy.ok() and linger_s > 0:
            end = time.monotonic() + linger_s
            while rclpy.ok() and time.monotonic() < end:
                ex.spin_once(timeout_sec=0.05)
        if exit_code is not None:
            status = exit_code(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (ParameterException, InvalidParameterValueException, InvalidParameterTypeException,
            ValueError, OSError) as exc:
        print(f'{prog}: error: {exc}', file=sys.stderr)
        status = 2
    finally:
        if ex is not None:
            ex.shutdown()
        if node is not None:
            close = getattr(node, 'close', None)
            if callable(close):
                close()
            node.destroy_node()
        rclpy.try_shutdown()
    return status
