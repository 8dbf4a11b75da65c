"""The composed graph as an object: namespaces, set-up/run/teardown, evidence instead of waits.

Two graphs under /vehicle_1 and /vehicle_2 run at the same time in one process (one ROS
domain): each bag holds its own graph's data only, checked against the offline model of its
own run (another speed and length than the other's), and no topic of the other graph.
"""
from __future__ import annotations

import json
import threading
import time

import numpy as np
import pytest
from afv_data.bags import bag_info

from afv_interfaces import names
from afv_interfaces.namespaces import NamespaceError, check_namespace
from afv_ride.cli.main import main
from afv_ride.graph import Graph, GraphError, GraphSettingError, run_graph
from afv_ride.run.offline import run_offline
from afv_ride.run.spec import RunSpec

SPECS = {'/vehicle_1': RunSpec.of(preset='paper', profile='paper-track', speed_kmh=30.0,
                                  duration_s=0.6),
         '/vehicle_2': RunSpec.of(preset='paper', profile='paper-track', speed_kmh=50.0,
                                  duration_s=0.9)}


def _until(condition, timeout_s: float) -> bool:
    """Poll ``condition`` (evidence from the ROS graph) until it holds or the deadline."""
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() > deadline:
            return False
        time.sleep(0.05)
    return True


def _see_each_other(graphs) -> bool:
    """Every graph's dynamics node knows every node and wheel-input publisher of both."""
    graphs = list(graphs)
    node_count = sum(len(g.nodes) for g in graphs)
    wheel_topics = {g.topic(names.WHEEL_INPUTS) for g in graphs}
    return all(len(g.dynamics.get_node_names_and_namespaces()) >= node_count
               and sum(g.dynamics.count_publishers(t) for t in wheel_topics) >= len(graphs)
               for g in graphs)


def _rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(values))))


def test_two_namespaced_graphs_in_one_process_keep_to_their_own_data(tmp_path):
    graphs = {ns: Graph(spec, bag_path=str(tmp_path / ns.strip('/')), namespace=ns,
                        run_metadata=json.dumps({'speed_kmh': spec.speed_kmh, 'ns': ns}))
              for ns, spec in SPECS.items()}
    results, errors = {}, {}

    def ride(ns):
        try:
            results[ns] = graphs[ns].run()
        except BaseException as exc:    # noqa: BLE001 - reported by the test thread
            errors[ns] = exc

    with graphs['/vehicle_1'], graphs['/vehicle_2']:
        # Both graphs exist and each has discovered the other's nodes and wheel-input
        # publisher (one ROS domain; DDS may take seconds) before they stream, together.
        assert _until(lambda: _see_each_other(graphs.values()), 60.0)
        threads = [threading.Thread(target=ride, args=(ns,)) for ns in graphs]
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join(timeout=600)
        assert not any(t.is_alive() for t in threads)
    assert errors == {}
    seat_rms = {}
    for ns, spec in SPECS.items():
        result = results[ns]
        inputs, offline = run_offline(spec)
        n = len(inputs)
        assert result.counters['runs'] == 1 and result.counters['backwards_stamps'] == 0
        assert result.counters['gaps'] == 0
        assert result.recorded[names.absolute(names.WHEEL_INPUTS, result.namespace)] == n
        assert result.complete and result.samples == n and result.namespace == ns
        info = bag_info(result.bag_path)
        assert info.topics and all(t.startswith(ns + '/') for t in info.topics), info.topics
        for topic in (names.WHEEL_INPUTS, names.SEAT_IMU, names.HEAD_IMU):
            assert info.topics[names.absolute(topic, ns)].message_count == n
        assert names.absolute(names.COMFORT, ns) in info.topics
        metadata = json.loads(info.custom_data['run_metadata'])
        assert metadata == {'speed_kmh': spec.speed_kmh, 'ns': ns}
        # The seat acceleration in this bag is this run's (offline model, same spec).
        _, seat = result.collector.series('seat')
        expected = offline.output('seat.acceleration')
        np.testing.assert_allclose(seat, expected, rtol=0, atol=1e-9 * np.abs(expected).max())
        seat_rms[ns] = _rms(seat)
    # ... and the two runs differ enough for that check to tell them apart.
    assert abs(seat_rms['/vehicle_1'] - seat_rms['/vehicle_2']) > 0.05 * max(seat_rms.values())


def test_teardown_always_happens_and_a_graph_runs_once(tmp_path):
    spec = RunSpec.of(preset='paper', duration_s=0.2)
    graph = Graph(spec, bag_path=str(tmp_path / 'bag'))
    with pytest.raises(GraphSettingError, match='set the graph up first'):
        graph.run()
    with pytest.raises(RuntimeError, match='boom'), graph:
        assert graph.context.ok()
        raise RuntimeError('boom')
    # torn down: context shut down, nodes destroyed, the bag closed and readable
    assert not graph.context.ok() and graph.nodes == [] and graph.executor is None
    assert (tmp_path / 'bag' / 'metadata.yaml').is_file()
    graph.teardown()        # twice is harmless

    with Graph(spec, bag_path=str(tmp_path / 'second')) as graph:
        result = graph.run()
        with pytest.raises(GraphSettingError, match='runs once'):
            graph.run()
    assert result.complete and result.final_status_recorded is True
    assert not graph.context.ok()


def test_a_graph_that_never_connects_fails_in_time_and_is_torn_down(tmp_path, monkeypatch):
    """Evidence, not a settle time: a consumer that never matches ends the set-up wait with
    an error naming the topic, after ready_timeout_s, and the graph is torn down.
    """
    spec = RunSpec.of(preset='paper', duration_s=0.2)
    graph = Graph(spec, bag_path=str(tmp_path / 'bag'), ready_timeout_s=1.0)
    monkeypatch.setattr(Graph, '_unmatched', lambda self: ['/nowhere'])
    with pytest.raises(GraphError, match='not connected after 1 s.*/nowhere'), graph:
        graph.run()
    assert not graph.context.ok()
    assert graph.terrain.samples_published == 0      # it never started streaming


def test_final_status_reaches_the_bag(tmp_path):
    """The last comfort status in the bag is the final one (no fixed wait before closing)."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    result = run_graph(RunSpec.of(preset='paper', duration_s=0.3), bag_path=str(tmp_path / 'b'))
    assert result.final_status_recorded is True
    mcap, = (tmp_path / 'b').glob('*.mcap')
    with open(mcap, 'rb') as f:
        comfort = [decoded for _, channel, _, decoded in make_reader(
            f, decoder_factories=[DecoderFactory()]).iter_decoded_messages()
            if channel.topic == names.absolute(names.COMFORT)]
    assert comfort and {s.message for s in comfort[-1].status} == {'final'}


@pytest.mark.parametrize('given, expected', [(None, '/'), ('', '/'), ('/', '/'),
                                             ('vehicle_1', '/vehicle_1'),
                                             ('/fleet/vehicle_2/', '/fleet/vehicle_2')])
def test_namespace_forms(given, expected):
    assert check_namespace(given) == expected


@pytest.mark.parametrize('bad', ['1vehicle', '/vehicle-1', '/a//b', 'a b', '~/x'])
def test_bad_namespace_is_refused_in_one_line_before_anything_runs(bad, tmp_path, capsys):
    with pytest.raises(NamespaceError, match='not a ROS namespace'):
        Graph(RunSpec.of(duration_s=0.2), namespace=bad)
    bag = tmp_path / 'bag'
    assert main(['ride', '--duration-s', '0.2', '--record', str(bag), '--namespace', bad]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and '--namespace' in err[0] and repr(bad) in err[0]
    assert not bag.exists()


def test_ride_namespace_option_records_under_the_namespace(tmp_path, capsys):
    bag = tmp_path / 'bag'
    assert main(['ride', '--duration-s', '0.3', '--record', str(bag), '--namespace',
                 'vehicle_3', '--json']) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload['complete'] is True
    info = bag_info(bag)
    assert all(t.startswith('/vehicle_3/') for t in info.topics), info.topics
    assert json.loads(info.custom_data['run_metadata'])['namespace'] == '/vehicle_3'
