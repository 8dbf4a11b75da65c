"""End-of-run figures and plot streamed from a bag: the figures equal those of the whole
record, computed here from the full arrays; the plot envelope keeps every bin's true
minimum and maximum and stays bounded.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from afv_data.bags import BagWriter
from afv_data.bags.messages import imu_bytes
from afv_data.end_of_run import (
    RIDE_OUTPUTS,
    BagCollector,
    MinMaxEnvelope,
    summarise_blocks,
    summarise_ride,
)
from scipy import signal

from afv_dynamics.comfort.absorbed_power import absorbed_power_sos
from afv_dynamics.comfort.weighting import weighting_sos

IMU = 'sensor_msgs/msg/Imu'
RATE_HZ = 1000.0


def _record(n: int, seed: int) -> np.ndarray:
    """A ride-like record: two modes, noise and a few sharp spikes (peaks a plot must keep)."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / RATE_HZ
    x = 2.0 * np.sin(2 * np.pi * 1.3 * t) + 0.7 * np.sin(2 * np.pi * 9.1 * t + 0.4)
    x += 0.2 * rng.standard_normal(n)
    for at in rng.choice(n, size=5, replace=False):
        x[at] += rng.choice([-1.0, 1.0]) * rng.uniform(8.0, 12.0)
    return x


def _whole_record_figures(x: np.ndarray) -> dict[str, float]:
    """ISO 2631-1 figures from the full array: filters run once over it, sums in numpy."""
    weighted = signal.sosfilt(weighting_sos('Wk', RATE_HZ), x)
    decay = math.exp(-1.0 / RATE_HZ)                # tau 1 s exponential running r.m.s.
    running = signal.lfilter([1 - decay], [1, -decay], weighted ** 2)
    absorbed = signal.sosfilt(absorbed_power_sos(RATE_HZ), x)
    a_w = math.sqrt(np.mean(weighted ** 2))
    return {'peak_m_s2': np.max(np.abs(x)), 'rms_m_s2': math.sqrt(np.mean(x ** 2)),
            'weighted_rms_m_s2': a_w, 'weighted_peak_m_s2': np.max(np.abs(weighted)),
            'vdv_m_s1_75': (np.sum(weighted ** 4) / RATE_HZ) ** 0.25,
            'mtvv_m_s2': math.sqrt(np.max(running)),
            'crest_factor': np.max(np.abs(weighted)) / a_w,
            'absorbed_power_w': np.mean(absorbed ** 2), 'duration_s': x.size / RATE_HZ}


def _random_blocks(rng, stamps, values, label):
    start = 0
    while start < len(values):
        size = int(rng.integers(1, 5000))
        yield label, stamps[start:start + size], values[start:start + size]
        start += size


def _interleaved(rng, streams):
    """Blocks of several labels interleaved at random, each label's in order."""
    iterators = [iter(s) for s in streams]
    while iterators:
        it = iterators[int(rng.integers(len(iterators)))]
        try:
            yield next(it)
        except StopIteration:
            iterators.remove(it)


def _check_envelope(stamps, x, env_stamps, env_values, max_bins):
    """Every point is a sample; each bin of the final width has its true min and max."""
    assert len(env_values) <= 2 * max_bins + 2
    assert (env_stamps[0], env_stamps[-1]) == (stamps[0], stamps[-1])
    assert np.all(np.diff(env_stamps) > 0)
    index = np.searchsorted(stamps, env_stamps)
    np.testing.assert_array_equal(stamps[index], env_stamps)
    np.testing.assert_array_equal(x[index], env_values)
    assert env_values.min() == x.min() and env_values.max() == x.max()
    width = -(-len(x) // max_bins)
    width = 1 << (width - 1).bit_length()           # bins double: a power of two
    for start in range(0, len(x), width):
        part = x[start:start + width]
        inside = env_values[(index >= start) & (index < start + width)]
        assert inside.min() == part.min() and inside.max() == part.max()


@pytest.mark.parametrize('n,max_bins', [(1, 8), (7, 8), (8, 8), (123_457, 1000), (50_000, 64)])
def test_envelope_keeps_each_bins_minimum_and_maximum(n, max_bins):
    rng = np.random.default_rng(n)
    x = _record(n, seed=n) if n > 10 else rng.standard_normal(n)
    stamps = 5 * 10**9 + np.arange(n, dtype=np.int64) * 1_000_000
    env = MinMaxEnvelope(max_bins)
    for _, s, v in _random_blocks(rng, stamps, x, 'x'):
        env.update(s, v)
    assert env.sample_count == n
    _check_envelope(stamps, x, *env.series(), max_bins)


def test_streamed_figures_equal_the_whole_record_figures():
    rng = np.random.default_rng(11)
    n = 60_000
    records = {'seat': _record(n, 1), 'head': 1.3 * _record(n, 2)}
    stamps = 10**9 + np.arange(n, dtype=np.int64) * 1_000_000
    blocks = _interleaved(rng, [_random_blocks(rng, stamps, x, label)
                                for label, x in records.items()])
    summary = summarise_blocks(blocks, RATE_HZ, max_bins=500)
    for label, x in records.items():
        got, want = summary.figures[label], _whole_record_figures(x)
        assert got['weighting'] == 'Wk'
        for key, value in want.items():
            assert got[key] == pytest.approx(value, rel=1e-9, abs=1e-12), (label, key)
        time_s, values = summary.plot_series[label]
        assert values.max() == x.max() and values.min() == x.min()
        assert time_s[0] == 0.0 and time_s[-1] == (n - 1) / RATE_HZ and len(values) <= 1002
    assert summary.sample_counts == {'seat': n, 'head': n}


def test_a_bag_is_summarised_block_by_block_as_its_arrays_are(tmp_path):
    n = 20_000
    records = {'seat': _record(n, 5), 'head': _record(n, 6)}
    stamps = 3 * 10**9 + np.arange(n, dtype=np.int64) * 1_000_000
    with BagWriter(tmp_path / 'ride') as writer:
        for topic in RIDE_OUTPUTS.values():
            writer.add_topic(topic, IMU)
        for i in range(n):
            for label, topic in RIDE_OUTPUTS.items():
                writer.write(topic, int(stamps[i]), imu_bytes(int(stamps[i]),
                                                              records[label][i], label))
    collector = BagCollector(tmp_path / 'ride')
    assert collector.sample_count('seat') == n
    summary = summarise_ride(collector, RATE_HZ)
    for label, x in records.items():
        want = _whole_record_figures(x)
        for key, value in want.items():
            assert summary.figures[label][key] == pytest.approx(value, rel=1e-9), (label, key)
        time_s, values = summary.plot_series[label]
        _check_envelope((stamps - stamps[0]) * 1e-9, x, time_s, values, 1000)
    s, v = collector.series('head')
    np.testing.assert_array_equal(v, records['head'])
    np.testing.assert_array_equal(s, stamps)


def test_too_short_a_run_has_no_figures():
    summary = summarise_blocks([('seat', np.array([1]), np.array([0.5]))], RATE_HZ)
    assert summary.figures == {} and summary.sample_counts == {'seat': 1, 'head': 0}
