"""LagMonitor on a fake wall clock: every lag is an injected, known value."""
import numpy as np
import pytest

from afv_dynamics.lag import LagMonitor

PERIOD_NS = 1_000_000


def _record(monitor, lags_s, t0_ns=1_700_000_000_000_000_000):
    """Outputs of samples k stamped t0 + k ms, published ``lags_s[k]`` after their stamp."""
    for k, lag in enumerate(lags_s):
        stamp = t0_ns + k * PERIOD_NS
        monitor.record(stamp, stamp + round(lag * 1e9))


def test_a_graph_keeping_real_time_is_not_behind():
    monitor = LagMonitor(limit_s=0.050, window=100)
    lags = np.full(300, 0.004)
    lags[7] = 0.012
    _record(monitor, lags)
    summary = monitor.summary()
    assert summary.applicable and summary.samples == 300 and summary.window_samples == 100
    assert summary.current_s == pytest.approx(0.004, abs=1e-9)
    assert summary.max_s == pytest.approx(0.012, abs=1e-9)
    assert summary.over_limit == 0 and not summary.behind
    assert summary.as_dict()['behind'] is False


def test_a_growing_lag_is_reported_behind_with_its_percentile_and_count():
    monitor = LagMonitor(limit_s=0.050, window=1000)
    lags = np.linspace(0.0, 0.999, 1000)          # falls 1 ms further behind every sample
    _record(monitor, lags)
    summary = monitor.summary()
    assert summary.current_s == pytest.approx(0.999, abs=1e-9)
    assert summary.max_s == pytest.approx(0.999, abs=1e-9)
    assert summary.p95_s == pytest.approx(np.percentile(lags, 95), abs=1e-9)
    assert summary.over_limit == int(np.sum(lags > 0.050))
    assert summary.behind and 'not keeping real time' in summary.describe()


def test_the_percentile_covers_only_the_recent_window():
    """An early stall is in the run's max and count, not in the recent p95."""
    monitor = LagMonitor(limit_s=0.050, window=100)
    _record(monitor, [0.5] * 10 + [0.002] * 200)
    summary = monitor.summary()
    assert summary.max_s == pytest.approx(0.5, abs=1e-9)
    assert summary.p95_s == pytest.approx(0.002, abs=1e-9)
    assert summary.over_limit == 10 and not summary.behind
    assert summary.fell_behind        # 10 of its first 10..100 outputs late: behind then
    assert 'fell behind real time during the run' in summary.describe()


def test_simulation_time_stamps_have_no_lag():
    monitor = LagMonitor()
    monitor.reset('fast mode: the stamps are simulation time')
    assert monitor.record(0, 1_700_000_000_000_000_000) is None
    summary = monitor.summary()
    assert not summary.applicable and not summary.behind and summary.samples == 0
    assert summary.as_dict() == {'applicable': False, 'limit_s': 0.05,
                                 'reason': 'fast mode: the stamps are simulation time'}
    assert 'not applicable' in summary.describe()
    monitor.reset()                                # a real-time run after it
    _record(monitor, [0.060] * 100)
    assert monitor.summary().behind


def test_one_late_sample_is_counted_but_is_not_falling_behind():
    """A start-up hiccup: in the max and the count; behind only when > 5 % are late."""
    monitor = LagMonitor(limit_s=0.050, window=1000)
    _record(monitor, [0.2] + [0.003] * 999)
    summary = monitor.summary()
    assert summary.max_s == pytest.approx(0.2, abs=1e-9) and summary.over_limit == 1
    assert not summary.behind and not summary.fell_behind
    monitor.reset()
    _record(monitor, [0.003] * 940 + [0.2] * 60)     # 6 % of the window late
    assert monitor.summary().behind and monitor.behind
    monitor.reset()
    _record(monitor, [0.003] * 950 + [0.2] * 50)     # exactly 5 %: not more than 5 %
    assert not monitor.behind


def test_too_few_outputs_say_nothing_about_falling_behind():
    monitor = LagMonitor(limit_s=0.050, window=1000)
    _record(monitor, [0.2] * 99)
    assert not monitor.behind and monitor.summary().over_limit == 99
    _record(monitor, [0.2])
    assert monitor.behind


def test_a_new_limit_judges_the_window_again():
    monitor = LagMonitor(limit_s=0.050, window=200)
    _record(monitor, [0.080] * 200)
    assert monitor.behind
    monitor.limit_s = 0.100
    assert not monitor.behind and not monitor.summary().behind


@pytest.mark.parametrize('limit, window', [(0.0, 10), (-1.0, 10), (0.05, 0)])
def test_bad_settings_are_refused(limit, window):
    with pytest.raises(ValueError):
        LagMonitor(limit, window)
