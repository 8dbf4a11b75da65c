"""`afv-ride compare` of recordings imported separately from ASCII files: their stamps start
at the files' modification times, which are no common clock, so the alignment must come
from the content, whatever those times are, and say when it is not sure (issue 8).
"""
from __future__ import annotations

import json
import os

import numpy as np
import pytest
from scipy import signal

from afv_ride.cli.compare import EXIT_NOT_CONFIDENT
from afv_ride.cli.main import main

FILE_RATE_HZ = 1000.0          # the ASCII files; the importer publishes at 1 kHz too
DELAY_S, GAIN = 0.137, 0.8     # injected into A: a(t) = GAIN * s(t - DELAY_S)
B_MTIME_NS = 1_700_000_000_000_000_000


def ride_signal(t: np.ndarray) -> np.ndarray:
    """A seat-like broadband record in closed form (so any delay is exact): 120 tones at
    fixed random frequencies 0.5-30 Hz (below the importer's 100 Hz low-pass) and phases.
    """
    rng = np.random.default_rng(2631)
    frequencies = rng.uniform(0.5, 30.0, 120)
    phases = rng.uniform(0.0, 2 * np.pi, 120)
    amplitudes = rng.uniform(0.2, 1.0, 120) / np.sqrt(120)
    return np.einsum('k,kn->n', amplitudes,
                     np.sin(2 * np.pi * frequencies[:, None] * t[None, :] + phases[:, None]))


def write_ascii(path, values: np.ndarray, mtime_ns: int):
    """The recording format: header lines, then time and acceleration columns."""
    t = np.arange(values.size) / FILE_RATE_HZ
    with path.open('w') as handle:
        handle.write('# seat accelerometer (test)\n# columns: time_s acceleration_m_s2\n')
        np.savetxt(handle, np.column_stack([t, values]), fmt=('%.5f', '%.9e'))
    os.utime(path, ns=(mtime_ns, mtime_ns))
    return path


def imported(capsys, text_file, bag):
    """``afv-ride daq import`` with its default recording start: the file's mtime."""
    assert main(['daq', 'import', str(text_file), '--time-column', '--out', str(bag),
                 '--no-progress']) == 0
    capsys.readouterr()
    return bag


def compare_json(capsys, *argv, status=0):
    assert main(['compare', *map(str, argv), '--json']) == status
    captured = capsys.readouterr()
    return json.loads(captured.out), captured.err


@pytest.fixture(scope='module')
def reference_file(tmp_path_factory):
    """B: 10 s of the ride signal, written first."""
    t = np.arange(int(10.0 * FILE_RATE_HZ)) / FILE_RATE_HZ
    return write_ascii(tmp_path_factory.mktemp('b') / 'b.txt', ride_signal(t), B_MTIME_NS)


# A written a second after B, a second before, an hour after (the stamp ranges overlap in
# the first two), and just as much before B as the delay: then its stamps line up the two
# contents exactly and only a common clock would make the lag 0.
@pytest.mark.parametrize('a_after_b_s', [1.0, -1.0, 3600.0, -DELAY_S])
def test_delay_and_gain_are_recovered_whatever_the_file_times(capsys, tmp_path,
                                                              reference_file, a_after_b_s):
    t = np.arange(int(10.0 * FILE_RATE_HZ)) / FILE_RATE_HZ
    a_file = write_ascii(tmp_path / 'a.txt', GAIN * ride_signal(t - DELAY_S),
                         B_MTIME_NS + round(a_after_b_s * 1e9))
    bag_a = imported(capsys, a_file, tmp_path / 'bag_a')
    bag_b = imported(capsys, reference_file, tmp_path / 'bag_b')
    out, _ = compare_json(capsys, bag_a, bag_b)
    assert out['lag_s'] == pytest.approx(DELAY_S, abs=1.0 / FILE_RATE_HZ)
    assert out['weighted_rms_ratio'] == pytest.approx(GAIN, rel=0.01)
    assert out['gain_least_squares'] == pytest.approx(GAIN, rel=0.01)
    assert out['stamp_alignment'] == 'start'
    assert out['alignment_confident'] is True


def test_a_lag_beyond_half_a_second_is_found(capsys, tmp_path):
    delay = 1.37
    t = np.arange(int(20.0 * FILE_RATE_HZ)) / FILE_RATE_HZ
    b_file = write_ascii(tmp_path / 'b.txt', ride_signal(t), B_MTIME_NS)
    a_file = write_ascii(tmp_path / 'a.txt', GAIN * ride_signal(t - delay), B_MTIME_NS + 2 * 10**9)
    out, _ = compare_json(capsys, imported(capsys, a_file, tmp_path / 'bag_a'),
                          imported(capsys, b_file, tmp_path / 'bag_b'))
    assert out['lag_s'] == pytest.approx(delay, abs=1.0 / FILE_RATE_HZ)
    assert out['weighted_rms_ratio'] == pytest.approx(GAIN, rel=0.01)
    assert out['alignment_confident'] is True and out['lag_at_search_limit'] is False
    assert out['lag_search_s'][0] < -delay and out['lag_search_s'][1] > delay


def independent_noise(seed: int, seconds: float) -> np.ndarray:
    """Band-limited (0.5-30 Hz) Gaussian noise, one seed per record."""
    sos = signal.butter(4, [0.5, 30.0], btype='bandpass', output='sos', fs=FILE_RATE_HZ)
    return signal.sosfilt(sos, np.random.default_rng(seed).standard_normal(
        int(seconds * FILE_RATE_HZ)))


def test_unrelated_records_are_not_confidently_aligned(capsys, tmp_path):
    a_file = write_ascii(tmp_path / 'a.txt', independent_noise(1, 10.0), B_MTIME_NS + 10**9)
    b_file = write_ascii(tmp_path / 'b.txt', independent_noise(2, 10.0), B_MTIME_NS)
    bag_a = imported(capsys, a_file, tmp_path / 'bag_a')
    bag_b = imported(capsys, b_file, tmp_path / 'bag_b')
    out, err = compare_json(capsys, bag_a, bag_b)
    assert out['alignment_confident'] is False
    assert 'correlation' in out['alignment_reason']
    assert 'not confident' in err
    assert out['lag_correlation'] < 0.5
    strict, err = compare_json(capsys, bag_a, bag_b, '--strict', status=EXIT_NOT_CONFIDENT)
    assert strict['alignment_confident'] is False and 'not confident' in err
    assert main(['compare', str(bag_a), str(bag_b), '--strict']) == EXIT_NOT_CONFIDENT
    assert 'NOT CONFIDENT' in capsys.readouterr().out
    # the same records lined up by their own content are confident, strict or not
    assert main(['compare', str(bag_a), str(bag_a), '--strict']) == 0
    assert 'alignment: confident' in capsys.readouterr().out
