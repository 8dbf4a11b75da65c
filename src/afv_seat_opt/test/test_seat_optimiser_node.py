"""seat_optimiser node in-process: good, bad, concurrent and cancelled requests, progress.

Every wait is on evidence (a result, a progress message, a log line) with a deadline; runs
that must still be going when the test acts are held inside their search by the test.
"""
import itertools
import json
import threading

import pytest

rclpy = pytest.importorskip('rclpy')

from diagnostic_msgs.msg import DiagnosticStatus  # noqa: E402
from rcl_interfaces.msg import Log  # noqa: E402

from afv_interfaces.testing import executor_with, ros_context, spin_until  # noqa: E402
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
            server.close()


def test_method1_request_gives_the_papers_numbers_on_the_latched_topic(graph):
    ex, server, client = graph
    assert client.set_request(ex, 'invariant-closed-form', occupant_mass_kg=61.0,
                              seat_mass_kg=10.0,
                              seat_stiffness_n_per_m=90000.0) == [(True, '')] * 4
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


@pytest.mark.parametrize('values, words', [
    ({'invariant_ga.cushion_stiffness_bounds_n_per_m': [59208.0, 39472.0]},
     ['invariant_ga.cushion_stiffness_bounds_n_per_m', 'lower bound 59208']),
    ({'method': 'simulated-annealing'}, ['method', 'simulated-annealing']),
    ({'invariant_closed_form.occupant_mass_kg': -61.0},
     ['invariant_closed_form.occupant_mass_kg']),          # refused by the descriptor range
    ({'invariant_ga.weights': [1.0, 1.0]}, ['invariant_ga.weights', '4 values']),
    ({'invariant_ga.weights': [0.0, 0.0, 0.0, 0.0]}, ['invariant_ga.weights', 'b1..b4']),
    ({'comfort.variables': ['seat_mass']}, ['comfort.variables', 'seat_mass']),
    ({'request_json': '{"seat_mass_bounds_kg": [12, 8]}'},
     ['request_json', 'seat_mass_bounds_kg']),
    ({'request_json': 'not json'}, ['request_json', 'not valid JSON']),
    ({'request_json': '[1, 2]'}, ['request_json', 'JSON object']),
    ({'request_json': '{"metod": "comfort"}'}, ["'metod'", "did you mean 'method'"]),
    ({'request_json': '{"method": "comfort", "travel_limt_m": 0.02}'},
     ["'travel_limt_m'", "did you mean 'travel_limit_m'"]),
    ({'request_json': '{"method": "comfort", "static_sag_limit_m": -0.01}'},
     ['request_json', 'static_sag_limit_m', '>= 0']),
    ({'request_json': '{"method": "comfort", "base": "floor"}'}, ["'base'", 'comfort']),
])
def test_invalid_requests_are_refused_with_a_reason_and_the_node_survives(graph, values,
                                                                          words):
    ex, server, client = graph
    [(ok, reason)] = client.set_parameters(ex, values)
    assert not ok
    for word in words:
        assert word in reason, reason
    assert client.set_request(ex, 'invariant-closed-form') == [(True, '')]
    ok, message = client.optimise(ex)
    assert ok, message


def test_request_json_applies_its_keys_to_the_parameters_users_read(graph):
    """What ``ros2 param get`` shows is what runs: request_json sets ``method`` and the
    method's parameters at once and reads back empty; a refused one changes nothing, not
    even the keys of it that were valid.
    """
    ex, server, client = graph
    assert client.get_parameters(ex, 'method', 'request_json') == {
        'method': 'invariant-ga', 'request_json': ''}          # the declared defaults
    text = json.dumps({'method': 'comfort', 'travel_limit_m': 0.02, 'speeds_kmh': [30, 50],
                       'population': 4})
    assert client.set_parameters(ex, {'request_json': text}) == [(True, '')]
    assert client.get_parameters(
        ex, 'method', 'comfort.travel_limit_m', 'comfort.speeds_kmh', 'comfort.population',
        'comfort.generations', 'request_json') == {
        'method': 'comfort', 'comfort.travel_limit_m': 0.02,
        'comfort.speeds_kmh': [30.0, 50.0], 'comfort.population': 4,
        'comfort.generations': 25, 'request_json': ''}
    # refused as a whole: the valid 'method' key of it is not applied either
    bad = json.dumps({'method': 'invariant-closed-form', 'occupant_mass_kg': 70.0,
                      'seat_mass_kg': -1.0})
    [(ok, reason)] = client.set_parameters(ex, {'request_json': bad})
    assert not ok and 'seat_mass_kg' in reason
    assert client.get_parameters(ex, 'method', 'invariant_closed_form.occupant_mass_kg') == {
        'method': 'comfort', 'invariant_closed_form.occupant_mass_kg': 61.0}
    # without "method" the keys are the current method's; the run takes what get shows
    assert client.set_parameters(ex, {'method': 'invariant-closed-form'}) == [(True, '')]
    assert client.set_parameters(ex, {'request_json': '{"occupant_mass_kg": 70.0}'}) == [
        (True, '')]
    shown = client.get_parameters(ex, 'method', 'invariant_closed_form.occupant_mass_kg')
    assert shown == {'method': 'invariant-closed-form',
                     'invariant_closed_form.occupant_mass_kg': 70.0}
    assert client.optimise(ex)[0]
    result = client.wait_result(ex, run_id=1, timeout=30.0)
    assert result['status'] == 'done' and result['method'] == 'invariant-closed-form'
    assert result['ms'] == 70.0 and result['request']['occupant_mass_kg'] == 70.0
    assert result['Ks'] == pytest.approx(90000.0 * 70.0 * 10.0 / 80.0 ** 2, rel=1e-12)


def test_request_json_and_a_parameter_of_the_same_set_never_disagree_silently(graph):
    """One atomic set (``SetParametersAtomically``, a launch or parameter file) holding
    request_json and a parameter it also sets: a disagreement is refused as a whole, an
    agreement applies once, and a ``method`` beside a request that names none is the
    request's method; what ``get`` shows afterwards is what runs.
    """
    from rclpy.parameter import Parameter
    ex, server, client = graph
    start = client.get_parameters(ex, 'method', 'comfort.travel_limit_m')
    clash = server.set_parameters_atomically([
        Parameter('request_json', value=json.dumps({'method': 'comfort'})),
        Parameter('method', value='invariant-ga')])
    assert not clash.successful and 'method' in clash.reason and 'comfort' in clash.reason
    clash = server.set_parameters_atomically([
        Parameter('comfort.travel_limit_m', value=0.03),
        Parameter('request_json', value=json.dumps({'method': 'comfort',
                                                    'travel_limit_m': 0.02}))])
    assert not clash.successful and 'comfort.travel_limit_m' in clash.reason
    assert client.get_parameters(ex, 'method', 'comfort.travel_limit_m') == start
    # agreeing values, and a method given beside a request that names none
    agreed = server.set_parameters_atomically([
        Parameter('method', value='comfort'),
        Parameter('request_json', value=json.dumps({'travel_limit_m': 0.02})),
        Parameter('comfort.population', value=4)])
    assert agreed.successful, agreed.reason
    assert client.get_parameters(ex, 'method', 'comfort.travel_limit_m', 'comfort.population',
                                 'request_json') == {
        'method': 'comfort', 'comfort.travel_limit_m': 0.02, 'comfort.population': 4,
        'request_json': ''}
    in_force = server.request()
    assert (in_force.method, in_force.travel_limit_m, in_force.population) == (
        'comfort', 0.02, 4)


def test_a_start_request_json_that_disagrees_with_a_start_parameter_is_refused():
    """At start (``-p``, a parameter file) as in a running node: request_json and a parameter
    it also sets to another value do not start the node; agreeing ones do.
    """
    from rclpy.parameter import Parameter

    from afv_interfaces.specs import SpecError
    request = json.dumps({'method': 'comfort', 'travel_limit_m': 0.02})
    with ros_context() as ctx:
        with pytest.raises(SpecError, match="sets method to 'comfort'.*'invariant-ga'"):
            SeatOptimiserNode(context=ctx, parameter_overrides=[
                Parameter('method', value='invariant-ga'),
                Parameter('request_json', value=request)])
        node = SeatOptimiserNode(context=ctx, parameter_overrides=[
            Parameter('method', value='comfort'), Parameter('request_json', value=request)])
        try:
            shown = {name: node.get_parameter(name).value
                     for name in ('method', 'comfort.travel_limit_m', 'request_json')}
            assert shown == {'method': 'comfort', 'comfort.travel_limit_m': 0.02,
                             'request_json': ''}
            assert node.request().travel_limit_m == 0.02
        finally:
            node.close()
            node.destroy_node()


def test_method2_over_the_node_gives_the_eq23_minimiser(graph):
    ex, server, client = graph
    assert all(ok for ok, _ in client.set_request(ex, 'invariant-ga', seed=2))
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


def hold_comfort_evaluations(monkeypatch, at: int):
    """Hold the comfort search at its ``at``-th model evaluation until ``resume`` is set:
    (paused, resume, evaluations) with ``evaluations`` appended by the worker thread.
    """
    from afv_seat_opt.comfort_opt import ComfortProblem
    real_evaluate = ComfortProblem.evaluate
    paused, resume = threading.Event(), threading.Event()
    evaluations = []

    def held_evaluate(self, values):
        evaluations.append(values['seat_stiffness'])
        if len(evaluations) == at:
            paused.set()
            resume.wait(60.0)
        return real_evaluate(self, values)

    monkeypatch.setattr(ComfortProblem, 'evaluate', held_evaluate)
    return paused, resume, evaluations


def test_parameters_and_result_are_answered_while_a_run_is_going(graph, monkeypatch):
    """The comfort run is held inside its search (at its 3rd model evaluation, a real
    optimisation before and after): every answer below arrives while the worker is alive
    and before evaluation 4, so before the run can finish. No timing involved: a node that
    ran the optimisation in its service callback, or held its lock during it, would not
    answer at all (the calls would time out).
    """
    ex, server, client = graph
    paused, resume, evaluations = hold_comfort_evaluations(monkeypatch, 3)
    assert all(ok for ok, _ in client.set_request(
        ex, 'comfort', population=2, generations=2, seed=2, static_sag_limit_m=0.1))
    try:
        ok, message = client.optimise(ex)
        assert ok and message.startswith('accepted: run 1'), message
        assert paused.wait(30.0), 'the run never reached its 3rd evaluation'
        assert server._worker.is_alive()
        # -- while the run is held mid-search ------------------------------------------
        assert client.get_parameters(ex, 'method', 'comfort.seed') == {
            'method': 'comfort', 'comfort.seed': 2}
        assert client.set_parameters(ex, {'comfort.seed': 3}) == [(True, '')]
        assert client.get_parameters(ex, 'comfort.seed') == {'comfort.seed': 3}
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
    assert all(ok for ok, _ in client.set_request(ex, 'comfort', preset='no-such-preset'))
    ok, message = client.optimise(ex)
    assert ok, message
    result = client.wait_result(ex, run_id=1, timeout=30.0)
    assert result['status'] == 'error' and 'no-such-preset' in result['error']
    last = client.wait_progress(ex, lambda p: p['run_id'] == 1 and p['finished'], 10.0)
    assert last['state'] == 'error' and last['level'] == DiagnosticStatus.ERROR
    assert client.set_request(ex, 'invariant-closed-form') == [(True, '')]
    assert client.optimise(ex)[0]
    assert client.wait_result(ex, run_id=2, timeout=30.0)['status'] == 'done'


def logs_of(node):
    """Text of the /rosout messages the node's process logs, collected as they come."""
    lines = []
    node.create_subscription(Log, '/rosout', lambda m: lines.append((m.name, m.msg)), 100)
    return lines


def test_a_cancelled_run_stops_latches_cancelled_and_the_node_runs_again(graph):
    """A comfort run with a budget of hours: the test waits for a progress message showing
    it inside its search, cancels, and gets the latched 'cancelled' result (the run could
    not have finished by itself); the node then takes a new run.
    """
    ex, server, client = graph
    logs = logs_of(client.node)
    assert client.cancel(ex) == (False, 'idle: no run is going')
    assert all(ok for ok, _ in client.set_request(ex, 'comfort', population=500,
                                                  generations=100000))
    assert client.optimise(ex) == (True, 'accepted: run 1 (comfort)')
    going = client.wait_progress(
        ex, lambda p: p['run_id'] == 1 and p['state'] == 'running' and p['evaluations'] > 0,
        timeout=60.0)
    assert going is not None, 'no progress message of the running search'
    assert going['stage'] == 'search' and going['method'] == 'comfort'
    assert client.cancel(ex) == (True, 'cancelling run 1')
    result = client.wait_result(ex, run_id=1, timeout=60.0)
    assert result is not None and result['status'] == 'cancelled', result
    assert result['evaluations'] >= going['evaluations']
    assert result['request']['population'] == 500
    assert 'seat_stiffness' not in result            # the dynamics node takes nothing from it
    ok, text = client.get_result(ex)
    assert ok and json.loads(text)['status'] == 'cancelled'
    last = client.wait_progress(ex, lambda p: p['run_id'] == 1 and p['finished'], 10.0)
    assert last['state'] == 'cancelled' and last['level'] == DiagnosticStatus.WARN
    late = SeatOptimiserClient(rclpy.create_node('late_joiner', context=server.context))
    ex.add_node(late.node)
    assert spin_until(ex, lambda: bool(late.results), timeout=10.0)
    assert late.results[-1]['status'] == 'cancelled'          # latched
    # the node takes the next run
    assert client.set_request(ex, 'invariant-closed-form') == [(True, '')]
    assert client.optimise(ex) == (True, 'accepted: run 2 (invariant-closed-form)')
    assert client.wait_result(ex, run_id=2, timeout=30.0)['status'] == 'done'
    assert spin_until(ex, lambda: any('run 2 done' in text for _, text in logs), 10.0)
    ours = [text for name, text in logs if name == 'seat_optimiser']
    assert any(t.startswith('run 1 accepted: comfort (population=500, generations=100000)')
               for t in ours), ours
    assert any(t.startswith('run 1 cancelled after') for t in ours), ours


def test_progress_is_monotonic_and_ends_with_the_results_objective(graph, monkeypatch):
    """A comfort run held at its 5th evaluation until a progress message of the running
    search has arrived (so the run is seen both running and done): counts never decrease,
    the best objective never worsens, and the last message, after which none comes, states
    'done' with exactly the result's objective; start and end are logged.
    """
    ex, server, client = graph
    logs = logs_of(client.node)
    paused, resume, _ = hold_comfort_evaluations(monkeypatch, 5)
    assert all(ok for ok, _ in client.set_request(ex, 'comfort', population=3, generations=3,
                                                  seed=3))
    try:
        assert client.optimise(ex)[0]
        assert paused.wait(30.0)
        assert client.wait_progress(ex, lambda p: p['state'] == 'running'
                                    and p['evaluations'] >= 4, timeout=30.0) is not None
    finally:
        resume.set()
    result = client.wait_result(ex, run_id=1, timeout=120.0)
    assert result['status'] == 'done', result
    assert spin_until(ex, lambda: any(p['finished'] for p in client.progress), 10.0)
    runs = [p for p in client.progress if p['run_id'] == 1]
    assert runs[-1]['finished'] and sum(p['finished'] for p in runs) == 1
    assert runs[-1]['state'] == 'done' and runs[-1]['level'] == DiagnosticStatus.OK
    assert runs[-1]['best_objective'] == result['objective']           # exact (repr)
    assert runs[-1]['evaluations'] >= result['n_evaluations']
    for before, after in itertools.pairwise(runs):
        assert after['evaluations'] >= before['evaluations']
        assert after['generations'] >= before['generations']
        assert after['elapsed_s'] >= before['elapsed_s']
        if before['best_objective'] is not None:
            assert after['best_objective'] <= before['best_objective']
    assert sum(p['state'] == 'running' for p in runs) >= 1
    assert spin_until(ex, lambda: any('run 1 done' in text for _, text in logs), 10.0)
    done = next(text for _, text in logs if 'run 1 done' in text)
    assert f"objective {result['objective']:.6g}" in done and 'Ks' in done
    assert any(text.startswith('run 1 accepted: comfort') for _, text in logs)
