"""The one stop-signal mechanism: :class:`StopRequest` over the process's :class:`StopSignals`
(no rclpy), and :func:`afv_interfaces.runner.spin_node`, which spins a node with it.
"""
from __future__ import annotations

import os
import signal
import time

import pytest

from afv_interfaces.executables import StopRequest, signal_name, stop_signals


def _signal_self(sig: int, seen) -> None:
    """Send ``sig`` to this process; return once ``seen()`` says it was handled."""
    os.kill(os.getpid(), sig)
    deadline = time.monotonic() + 10.0
    while not seen():
        assert time.monotonic() < deadline, f'{signal_name(sig)} not handled'
        time.sleep(0.001)


def test_a_stop_request_records_the_signal_and_is_the_importers_hook():
    with stop_signals(raising=True) as process:
        with StopRequest() as stop:
            assert not stop.is_set() and stop(0) is None
            _signal_self(signal.SIGTERM, stop.is_set)       # recorded, not raised
            assert stop(123) == signal.SIGTERM == stop.signal_number
            _signal_self(signal.SIGINT, lambda: process.count == 2)
            assert stop.signal_number == signal.SIGTERM     # the first one counts
        assert process.raising                              # the set-up's mode is back ...
        _signal_self(signal.SIGINT, lambda: process.count == 3)   # ... yet a stop was asked:
        assert process.requested == signal.SIGTERM          # no later signal raises


def test_stop_requests_nest_and_give_the_set_up_its_raising_mode_back():
    with stop_signals(raising=True) as process:
        with StopRequest(), StopRequest() as inner:
            assert not process.raising
        assert process.raising and not inner.is_set()
        with pytest.raises(KeyboardInterrupt):              # no stop asked: set-up again
            os.kill(os.getpid(), signal.SIGINT)
            deadline = time.monotonic() + 10.0
            while time.monotonic() < deadline:
                time.sleep(0.001)


def test_a_stop_request_of_its_own_restores_the_handlers():
    before = signal.getsignal(signal.SIGTERM)
    with StopRequest():
        assert signal.getsignal(signal.SIGTERM) is not before
    assert signal.getsignal(signal.SIGTERM) is before


def test_spin_node_stops_between_callbacks_then_calls_on_stop(guarded_init, capsys):
    """SIGTERM sent from inside a timer callback: that callback runs to its end (its count
    follows the signal), no other runs after it, ``on_stop`` is called once with the node,
    the node is told the signal and the status is 0. DDS on the loopback (``guarded_init``).
    """
    from rclpy.node import Node

    from afv_interfaces.runner import spin_node

    class Ticking(Node):
        def __init__(self) -> None:
            super().__init__('stop_request_probe')
            self.ticks = 0
            self.stopped_by = None
            self.timer = self.create_timer(0.001, self.tick)

        def tick(self) -> None:
            if self.ticks == 2:
                os.kill(os.getpid(), signal.SIGTERM)
            self.ticks += 1                 # after the signal: still counted

    built, stopped = [], []

    def build() -> Ticking:
        built.append(Ticking())
        return built[0]

    def on_stop(node: Ticking) -> None:
        stopped.append(node.ticks)
        node.timer.cancel()

    with stop_signals(raising=True):
        assert spin_node(build, 'probe', [], on_stop=on_stop, linger_s=0.1) == 0
    node, = built
    assert guarded_init == [True]
    assert stopped == [3] and node.ticks == 3       # no tick after the one that signalled
    assert node.stopped_by == 'SIGTERM'
    assert capsys.readouterr().err == ''
