"""Test support for node tests: isolated rclpy contexts, bounded spinning, executables
under test (their output, signals, sockets).

Every context created here joins the domain of ``ROS_DOMAIN_ID`` (each test run sets its
own), 42 when it is unset: not rcl's default 0 (what ``afv-ride ride`` and the nodes use),
so that a test never joins a graph running on the default domain. Before it starts, DDS is
put on the loopback (:func:`afv_interfaces.executables.localhost_only` sets the project's
Fast DDS profile in the environment); a context is refused only if DDS would still not stay
on the loopback (a profile of the caller's own with a wider discovery range).
"""
from __future__ import annotations

import contextlib
import os
import re
import socket
import subprocess
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass

import rclpy
from rclpy.context import Context
from rclpy.executors import Executor, SingleThreadedExecutor

from afv_interfaces.executables import dds_is_loopback, localhost_only


def require_localhost_discovery() -> None:
    """Make sure DDS stays on the loopback (set it up if the caller forgot)."""
    localhost_only()
    if not dds_is_loopback():
        raise RuntimeError('DDS would not stay on the loopback in this environment '
                           '(FASTRTPS_DEFAULT_PROFILES_FILE, ROS_AUTOMATIC_DISCOVERY_RANGE)')


def domain_id() -> int:
    """The tests' ROS domain: ``ROS_DOMAIN_ID``, 42 when unset (see the module docstring)."""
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


# --- executables under test: their output, signals, sockets ------------------------------
class LoggedProcess:
    """An executable run under test: stdout and stderr collected line by line as they come.

    ``wait_for_line(pattern)`` waits (with a deadline) for evidence in its output;
    ``text`` is everything it wrote. Killed (SIGKILL) on exit of the ``with`` block if
    still running.
    """

    def __init__(self, argv: Sequence[str], env: dict[str, str] | None = None, **kwargs) -> None:
        self.argv = [str(a) for a in argv]
        self.proc = subprocess.Popen(self.argv, stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, env=env, text=True, **kwargs)
        self.pid = self.proc.pid
        self.lines: dict[str, list[str]] = {'stdout': [], 'stderr': []}
        self._changed = threading.Condition()
        self._readers = [threading.Thread(target=self._read, args=(name, stream), daemon=True)
                         for name, stream in (('stdout', self.proc.stdout),
                                              ('stderr', self.proc.stderr))]
        for reader in self._readers:
            reader.start()

    def _read(self, name: str, stream) -> None:
        for line in stream:
            with self._changed:
                self.lines[name].append(line.rstrip('\n'))
                self._changed.notify_all()

    @property
    def stderr(self) -> str:
        with self._changed:
            return '\n'.join(self.lines['stderr'])

    @property
    def stdout(self) -> str:
        with self._changed:
            return '\n'.join(self.lines['stdout'])

    @property
    def text(self) -> str:
        return self.stdout + '\n' + self.stderr

    def wait_for_line(self, pattern: str, timeout: float = 30.0) -> str | None:
        """The first output line matching ``pattern`` (regex), or None at the deadline or
        when the process has ended without writing it.
        """
        regex = re.compile(pattern)
        end = time.monotonic() + timeout
        with self._changed:
            while True:
                for name in ('stderr', 'stdout'):
                    for line in self.lines[name]:
                        if regex.search(line):
                            return line
                left = end - time.monotonic()
                if left <= 0 or (self.proc.poll() is not None
                                 and not any(r.is_alive() for r in self._readers)):
                    return None
                self._changed.wait(min(left, 0.1))

    def signal(self, sig: int) -> bool:
        """Send ``sig``; False when the process has already ended."""
        if self.proc.poll() is not None:
            return False
        with contextlib.suppress(ProcessLookupError):
            self.proc.send_signal(sig)
        return True

    def wait(self, timeout: float = 60.0, repeat: int | None = None,
             every_s: float = 0.02) -> int:
        """Exit status (waiting at most ``timeout``); with ``repeat``, send that signal again
        every ``every_s`` seconds until the process ends (a second Ctrl-C, and more).
        """
        end = time.monotonic() + timeout
        while True:
            try:
                status = self.proc.wait(timeout=every_s if repeat is not None else
                                        max(end - time.monotonic(), 0.0))
                break
            except subprocess.TimeoutExpired:
                if time.monotonic() > end:
                    raise
                if repeat is not None:
                    self.signal(repeat)
        for reader in self._readers:
            reader.join(5.0)
        return status

    def __enter__(self) -> LoggedProcess:
        return self

    def __exit__(self, *exc) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
        for reader in self._readers:
            reader.join(5.0)


def mapped_files(pid: int) -> set[str]:
    """Files mapped into ``pid`` (shared libraries, extension modules); empty if it ended."""
    try:
        with open(f'/proc/{pid}/maps') as f:
            return {line.split(None, 5)[5].strip() for line in f if len(line.split(None, 5)) > 5}
    except OSError:
        return set()


@dataclass(frozen=True)
class BoundSocket:
    """A socket of a process as the kernel's table shows it."""

    protocol: str          # 'udp', 'udp6', 'tcp', 'tcp6'
    address: str           # local address it is bound to
    port: int
    inode: int

    @property
    def loopback(self) -> bool:
        return self.address.startswith('127.') or self.address == '::1'


def _socket_inodes(pid: int) -> set[int]:
    inodes = set()
    with contextlib.suppress(OSError):
        for fd in os.listdir(f'/proc/{pid}/fd'):
            with contextlib.suppress(OSError):
                link = os.readlink(f'/proc/{pid}/fd/{fd}')
                if link.startswith('socket:['):
                    inodes.add(int(link[8:-1]))
    return inodes


def _address(hex_address: str) -> str:
    raw = bytes.fromhex(hex_address)
    if len(raw) == 4:
        return socket.inet_ntop(socket.AF_INET, raw[::-1])
    # IPv6: four 32-bit words, each in host (little-endian) order
    return socket.inet_ntop(socket.AF_INET6, b''.join(raw[i:i + 4][::-1] for i in range(0, 16, 4)))


def bound_sockets(pid: int) -> list[BoundSocket]:
    """Every UDP and TCP socket ``pid`` holds, with the local address it is bound to
    (/proc/PID/net/{udp,udp6,tcp,tcp6} matched with the socket inodes of /proc/PID/fd).
    """
    mine = _socket_inodes(pid)
    found = []
    for protocol in ('udp', 'udp6', 'tcp', 'tcp6'):
        try:
            with open(f'/proc/{pid}/net/{protocol}') as f:
                rows = f.read().splitlines()[1:]
        except OSError:
            continue
        for row in rows:
            fields = row.split()
            address, port = fields[1].split(':')
            inode = int(fields[9])
            if inode in mine:
                found.append(BoundSocket(protocol, _address(address), int(port, 16), inode))
    return found
