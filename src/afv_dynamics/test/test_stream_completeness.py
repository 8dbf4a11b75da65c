"""RideStream knows whether a run is complete: seen samples against the announced count.

Pure core, no ROS: the counts are the test's own (samples fed, count announced).
"""
import numpy as np
import pytest

from afv_dynamics.model import build_model, load_preset
from afv_dynamics.stream import RideStream, RunCompleteness

PERIOD_NS = 1_000_000       # 1 kHz


def _feed(stream, count, first_index=0):
    u = np.zeros(14)
    for k in range(first_index, first_index + count):
        stream.feed(k * PERIOD_NS, u)


@pytest.fixture(scope='module')
def model():
    return build_model(load_preset('paper'))


def test_a_run_cut_short_and_ended_by_idle_is_incomplete(model):
    stream = RideStream(model)
    stream.announce(6000)                    # the terrain's 'started' comes before its samples
    _feed(stream, 3000)
    assert stream.completeness() == RunCompleteness(3000, 6000, False)
    ended = stream.reset()                   # what the node does at its idle timeout
    assert ended.complete is False and ended.missing == 3000
    assert ended.as_dict() == {'complete': False, 'samples_seen': 3000,
                               'samples_announced': 6000, 'terrain_done': False}
    assert '3000 of 6000' in ended.describe() and "never said 'done'" in ended.describe()
    assert stream.counters.incomplete_runs == 1 and stream.counters.problems == 1


def test_a_run_fed_in_full_and_done_is_complete(model):
    stream = RideStream(model)
    stream.announce(6000)
    _feed(stream, 6000)
    stream.mark_done()
    now = stream.completeness()
    assert now.complete is True and now.missing == 0 and now.terrain_done
    ended = stream.reset()
    assert ended == now and ended.as_dict()['complete'] is True
    assert stream.counters.incomplete_runs == 0 and stream.counters.problems == 0


def test_done_with_samples_missing_is_incomplete(model):
    """The terrain said done but some samples never arrived: lost, not complete."""
    stream = RideStream(model)
    stream.announce(600)
    _feed(stream, 590)
    stream.mark_done()
    ended = stream.reset()
    assert ended.complete is False and ended.missing == 10 and 'lost' in ended.describe()


def test_each_run_has_its_own_count_and_an_unannounced_run_is_unknown(model):
    stream = RideStream(model)
    stream.announce(100)
    _feed(stream, 100)
    assert stream.reset().complete is True
    _feed(stream, 50, first_index=1000)      # nothing announced this time
    run = stream.completeness()
    assert run == RunCompleteness(50, None, False) and run.complete is None
    assert run.as_dict()['complete'] is None and 'unknown' in run.describe()
    assert stream.reset().complete is None
    assert stream.counters.incomplete_runs == 0
    assert stream.counters.samples == 150 and stream.counters.runs == 2


def test_a_reset_without_samples_ends_no_run(model):
    stream = RideStream(model)
    stream.announce(100)
    assert stream.reset() is None
    assert stream.counters.incomplete_runs == 0
    assert stream.completeness().samples_announced is None     # the announcement was that run's


def test_a_negative_announced_count_is_refused(model):
    with pytest.raises(ValueError, match='-1'):
        RideStream(model).announce(-1)
