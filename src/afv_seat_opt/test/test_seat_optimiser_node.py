"""seat_optimiser node in-process: good, bad and concurrent requests."""
import json
import threading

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
    ({'request_json': '{"metod": "comfort"}'}, 'metod'),            # a typo is not ignored
    ({'request_json': '{"method": "comfort", "travel_limt": 0.02}'}, 'travel_limt'),
    ({'request_json': '{"static_sag_limit": -0.01}'}, 'static_sag_limit'),
])
def test_invalid_requests_are_refused_with_a_reason_and_the_node_survives(graph, values, field):
    ex, server, client = graph
    [(ok, reason)] = client.set_request(ex, **values)
    assert not ok and field in reason
    assert client.set_request(ex, method='invariant-closed-form') == [(True, '')]
    ok, message = client.optimise(ex)
    assert ok, message


def test_request_json_with_an_unknown_key_leaves_the_request_unchanged(graph):
    ex, server, client = graph
    [(ok, reason)] = client.set_request(ex, request_json='{"metod": "comfort"}')
    assert not ok and "'metod'" in reason and "did you mean 'method'" in reason
    assert client.get_request(ex, 'request_json', 'method') == {
        'request_json': '', 'method': 'invariant-ga'}           # the declared defaults


def test_method2_over_the_node_gives_the_eq23_minimiser(graph):
    ex, server, client = graph
    assert all(ok for ok, _ in client.set_request(ex, method='invariant-ga', seed=2))
    ok, message = client.optimise(ex)
    assert ok, message
    result = client.wait_result(ex, run_id=1, timeout=60.0)
    assert result is not None and result['status'] == 'done'
    assert result['Ks'] == pytest.approx(39472.0, rel=1e-6)   # eq-23 lower bound minimiser
    for key in ('ms', 'mt', 'Cs', 'Ks', 'Kt', 'objective'):
        assert key in result
    assert result['objective'] < 1e27 < 2.85e39


#: Mass on the seat suspension of the plausible preset (plausible.yaml: occupant head 4.17,
#: upper torso 15.0, lower torso 5.5, thigh/pelvis 36.0; seat 10.0 kg) and its g.
SUPPORTED_MASS, G = 4.17 + 15.0 + 5.5 + 36.0 + 10.0, 9.81


def test_parameters_and_result_are_answered_while_a_run_is_going(graph, monkeypatch):
    """The comfort run is held inside its search (at its 3rd model evaluation, a real
    optimisation before and after): every answer below arrives while the worker is alive
    and before evaluation 4, so before the run can finish. No timing involved: a node that
    ran the optimisation in its service callback, or held its lock during it, would not
    answer at all (the calls would time out)."""
    from afv_seat_opt.comfort_opt import ComfortProblem
    ex, server, client = graph
    real_evaluate = ComfortProblem.evaluate
    paused, resume = threading.Event(), threading.Event()
    evaluations = []                  # appended by the worker thread only

    def held_evaluate(self, values):
        evaluations.append(values['seat_stiffness'])
        if len(evaluations) == 3:
            paused.set()
            resume.wait(60.0)
        return real_evaluate(self, values)

    monkeypatch.setattr(ComfortProblem, 'evaluate', held_evaluate)
    assert all(ok for ok, _ in client.set_request(
        ex, method='comfort', comfort_population=2, comfort_generations=2, seed=2,
        static_sag_limit=0.1))
    try:
        ok, message = client.optimise(ex)
        assert ok and message.startswith('accepted: run 1'), message
        assert paused.wait(30.0), 'the run never reached its 3rd evaluation'
        assert server._worker.is_alive()
        # -- while the run is held mid-search ------------------------------------------
        assert client.get_request(ex, 'method', 'seed') == {'method': 'comfort', 'seed': 2}
        assert client.set_request(ex, seed=3) == [(True, '')]
        assert client.get_request(ex, 'seed') == {'seed': 3}
        assert client.get_result(ex) == (False, 'running: run 1')
        assert client.optimise(ex) == (False, 'busy: run 1 is running')
        assert len(evaluations) == 3 and server._worker.is_alive()
    finally:
        resume.set()
    result = client.wait_result(ex, run_id=1, timeout=60.0)
    assert result is not None and result['status'] == 'done', result
    # the run went on after the answers: they came before its completion
    assert len(evaluations) > 3 and not server._worker.is_alive()
    assert result['request']['seed'] == 2          # the set made mid-run did not leak in
    ok, text = client.get_result(ex)
    assert ok and json.loads(text)['run_id'] == 1
    # comfort headline: Ks, Cs are the seat suspension; its static sag is within the limit
    assert (result['Ks'], result['Cs']) == (result['seat_stiffness'], result['seat_damping'])
    assert SUPPORTED_MASS * G / result['Ks'] <= 0.1 * (1 + 1e-12)
    assert result['cushion_stiffness'] == 49340.0           # plausible.yaml, not optimised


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
