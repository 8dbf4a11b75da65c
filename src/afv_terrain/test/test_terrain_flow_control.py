"""Fast-mode flow control across processes (afv_terrain.pacing.Acknowledgements): no ROS.

A simulation of consumers that take samples at their own speeds, acknowledging as the
contract says (afv_interfaces.flow.Acknowledger): the oracle is a queue per consumer that
counts what it holds; it must never exceed the window (so never the KEEP_LAST depth), and
every sample of the run must reach every consumer once, in order.
"""
import pytest

from afv_interfaces.flow import Acknowledger
from afv_terrain.pacing import Acknowledgements, Pacer, Throttle

RATE = 1000.0


def _fast_pacer(count, origin_ns=0, batch=50):
    return Pacer('fast', RATE, count, Throttle(fast_batch=batch), start_ns=0,
                 stamp_origin_ns=origin_ns)


def test_no_consumer_no_flow_control():
    assert Acknowledgements().credit(_fast_pacer(10), 100) is None


@pytest.mark.parametrize('speeds', [(1, 7), (3, 3), (50, 1)])
def test_the_slowest_consumer_paces_and_nothing_overflows(speeds):
    """Each step every consumer takes ``speed`` samples from its queue; the terrain ticks."""
    n, window = 3000, 200
    pacer = _fast_pacer(n)
    acks = Acknowledgements()
    consumers = {f'/c{i}': (speed, Acknowledger(every=10), [], []) for i, speed in
                 enumerate(speeds)}
    for name in consumers:
        acks.record(name, 0)            # the announcement
    acks.run_started(pacer.stamp_origin_ns)
    while not (pacer.done and all(not queue for _, _, queue, _ in consumers.values())):
        tick = pacer.tick(0, acks.credit(pacer, window))
        for _, _, queue, _ in consumers.values():
            queue.extend(pacer.stamp_ns(k) for k in tick.indices)
            assert len(queue) <= window + 1     # + 1: the announcement's stamp 0 is sample 0
        for name, (speed, acker, queue, seen) in consumers.items():
            for _ in range(min(speed, len(queue))):
                stamp = queue.pop(0)
                seen.append(stamp)
                ack = acker.processed(stamp)
                if ack is not None:
                    acks.record(name, ack)
            ack = acker.due()           # the steady timer
            if ack is not None:
                acks.record(name, ack)
    for _, _, _, seen in consumers.values():
        assert seen == [pacer.stamp_ns(k) for k in range(n)]


def test_a_consumer_that_joins_mid_run_is_waited_for_once_it_caught_up():
    pacer = _fast_pacer(1000, origin_ns=10_000_000_000)
    acks = Acknowledgements()
    acks.record('/a', 0)
    acks.run_started(pacer.stamp_origin_ns)
    pacer.tick(0, acks.credit(pacer, 100))          # 50 published
    acks.record('/late', 0)                          # announced mid-run: not waited for yet
    assert acks.waited == ['/a'] and acks.credit(pacer, 100) == 50
    acks.record('/late', pacer.stamp_ns(9))          # it took sample 9 of this run
    assert acks.waited == ['/a', '/late']
    acks.record('/a', pacer.stamp_ns(49))
    assert acks.credit(pacer, 100) == 100 - (50 - 10)


def test_an_earlier_run_s_acks_count_nothing_and_a_dropped_consumer_holds_nothing():
    first = _fast_pacer(100)
    acks = Acknowledgements()
    acks.record('/a', first.stamp_ns(99))            # the whole first run
    acks.record('/b', first.stamp_ns(99))
    second = _fast_pacer(100, origin_ns=first.stamp_ns(100))
    acks.run_started(second.stamp_origin_ns)
    second.tick(0, acks.credit(second, 30))
    assert second.published == 30 and acks.credit(second, 30) == 0
    acks.record('/a', second.stamp_ns(29))
    assert acks.credit(second, 30) == 0              # /b has taken nothing of this run
    assert acks.drop('/b') and acks.credit(second, 30) == 30
    assert not acks.drop('/b') and acks.consumers == ['/a']


def test_acks_never_go_back():
    acks = Acknowledgements()
    acks.record('/a', 500)
    acks.record('/a', 100)          # an older ack delivered late
    assert acks.stamps == {'/a': 500}


def test_acknowledger_every_n_and_on_the_timer():
    acker = Acknowledger(every=3)
    assert acker.due() is None                      # nothing processed yet
    assert [acker.processed(s) for s in (1, 2, 3, 4)] == [None, None, 3, None]
    assert acker.due() == 4 and acker.due() is None
