"""seat_optimiser node in-process: good, bad and concurrent requests."""
import json

import pytest

rclpy = pytest.importorskip('rclpy')

from afv_dynamics.nodes.testing import executor_with, ros_context, spin_until  # noqa: E402
from afv_seat_opt.nodes.client import SeatOptimiserClient  # noqa: E402
from afv_seat_opt.nodes.seat_optimiser_node import SeatOptimiserNode  # noqa: E402


@pytest.fixture
def graph():
    with ros_context() as ctx:
        server = SeatOptimiserNode(context=ctx)
        user = rclpy.create_node('seat_opt_test_client', context=ctx)
        client = SeatOptimiserClient(user)
        with executor_with(ctx, server, user) as ex:
            yield ex, server, client
            server.wait_idle(30.0)


def test_method1_request_gives_the_papers_numbers_on_the_latched_topic(graph):
    ex, server, client = graph
    assert client.set_request(ex, method='invariant-closed-form', ms=61.0, mt=10.0,
                              Kt=90000.0) == [(True, '')] * 4
    ok, message = client.optimise(ex)
    assert ok and message.startswith('accepted: run 1')
    result = client.wait_result(ex, run_id=1, timeout=20.0)
    assert result['status'] == 'done'
    assert result['Ks'] == pytest.approx(10890.70, abs=0.01)
    assert result['Cs'] == pytest.approx(806.94, abs=0.01)
    assert 'seat_stiffness' not in result          # cushion values, not the seat (ERRATA 11)
    ok, text = client.get_result(ex)
    assert ok and json.loads(text)['Ks'] == pytest.approx(result['Ks'])
    # a late joiner still gets the latched result
    late = SeatOptimiserClient(rclpy.create_node('late_joiner', context=server.context))
    ex.add_node(late.node)
    assert spin_until(ex, lambda: bool(late.results), timeout=10.0)
    assert late.results[-1]['run_id'] == 1


@pytest.mark.parametrize('values, field', [
    ({'bounds_Ks': [59208.0, 39472.0]}, 'bounds_Ks'),
    ({'method': 'simulated-annealing'}, 'method'),
    ({'ms': -61.0}, ''),                            # refused by the descriptor range
    ({'weights': [1.0, 1.0]}, 'weights'),
    ({'request_json': '{"bounds_mt": [12, 8]}'}, 'bounds_mt'),
    ({'request_json': 'not json'}, 'request_json'),
])
def test_invalid_requests_are_refused_with_a_reason_and_the_node_survives(graph, values, field):
    ex, server, client = graph
    [(ok, reason)] = client.set_request(ex, **values)
    assert not ok and field in reason
    assert client.set_request(ex, method='invariant-closed-form') == [(True, '')]
    ok, message = client.optimise(ex)
    assert ok, message


def test_concurrent_request_is_busy_and_node_stays_responsive(graph):
    ex, server, client = graph
    assert all(ok for ok, _ in client.set_request(ex, method='invariant-ga', seed=2))
    ok, message = client.optimise(ex)
    assert ok, message
    ok2, message2 = client.optimise(ex)
    assert not ok2 and message2.startswith('busy')
    ok3, message3 = client.get_result(ex)
    running = not ok3
    # parameters are still answered while the run goes on
    assert client.set_request(ex, seed=3) == [(True, '')]
    result = client.wait_result(ex, run_id=1, timeout=60.0)
    assert result is not None and result['status'] == 'done'
    assert running or ok3
    assert result['Ks'] == pytest.approx(39472.0, rel=1e-6)   # eq-23 lower bound minimiser
    for key in ('ms', 'mt', 'Cs', 'Ks', 'Kt', 'objective'):
        assert key in result
    assert result['objective'] < 1e27 < 2.85e39


def test_error_during_a_run_is_published_not_fatal(graph):
    ex, server, client = graph
    assert all(ok for ok, _ in client.set_request(
        ex, method='comfort', preset='no-such-preset'))
    ok, message = client.optimise(ex)
    assert ok, message
    result = client.wait_result(ex, run_id=1, timeout=30.0)
    assert result['status'] == 'error' and 'no-such-preset' in result['error']
    assert client.set_request(ex, method='invariant-closed-form') == [(True, '')]
    assert client.optimise(ex)[0]
    assert client.wait_result(ex, run_id=2, timeout=30.0)['status'] == 'done'
