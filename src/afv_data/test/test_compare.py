"""afv_data.compare on hand-computable signals: sinusoids, known gains and delays."""
from __future__ import annotations

import math

import numpy as np
import pytest
from afv_data.compare import (
    MIN_PEAK_CORRELATION,
    MIN_PEAK_RATIO,
    AccelerationSignal,
    CompareError,
    SignalSourceError,
    apply_highpass,
    compare_signals,
    estimate_lag,
    parabolic_offset,
    read_text_signal,
)
from scipy import signal

from afv_dynamics.comfort import FIGURE_KEYS, signal_figures, weighting_response

RATE = 1000.0


def transient(t, delay=0.0):
    """A smooth burst (zero at both ends of 0..3 s): Gaussian envelope times two tones."""
    s = t - delay
    envelope = np.exp(-((s - 1.5) / 0.3) ** 2)
    return envelope * (np.sin(2 * np.pi * 3.0 * s) + 0.5 * np.sin(2 * np.pi * 7.3 * s))


def sig(t, x, name='x', clock=None):
    return AccelerationSignal(t, x, source=name, clock=clock)


def test_sinusoid_rms_and_peak():
    t = np.arange(0, 2.0, 1 / RATE)               # 10 whole periods, samples hit the peaks
    amplitude = 2.5
    figures = signal_figures(amplitude * np.sin(2 * np.pi * 5.0 * t), RATE)
    assert figures.rms_m_s2 == pytest.approx(amplitude / math.sqrt(2), rel=1e-12)
    assert figures.peak_m_s2 == pytest.approx(amplitude, rel=1e-12)


@pytest.mark.parametrize('rate', [1000.0, 250.0])   # 250 Hz: upsampled for the Wk filter
def test_weighted_rms_of_a_sinusoid_is_the_analogue_wk_gain(rate):
    t = np.arange(0, 30.0, 1 / rate)
    amplitude, frequency = 1.0, 5.0
    x = amplitude * np.sin(2 * np.pi * frequency * t)
    expected = abs(weighting_response('Wk', frequency)) * amplitude / math.sqrt(2)
    assert signal_figures(x, rate).weighted_rms_m_s2 == pytest.approx(expected, rel=0.01)


def test_signal_against_itself():
    t = np.arange(0, 3.0, 1 / RATE)
    x = transient(t)
    result = compare_signals(sig(t, x, 'a', 'one clock'), sig(t, x, 'b', 'one clock'))
    assert result.correlation == pytest.approx(1.0, abs=1e-12)
    assert result.difference_rms == pytest.approx(0.0, abs=1e-9)
    assert result.weighted_rms_ratio == pytest.approx(1.0, abs=1e-12)
    assert result.lag_s == pytest.approx(0.0, abs=1e-6)
    assert result.stamp_alignment == 'absolute' and 'one clock' in result.stamp_reason
    assert result.alignment_confident


@pytest.mark.parametrize('delay', [0.01234, -0.0271, 0.1005])
def test_lag_and_gain_of_a_delayed_gained_copy(delay):
    t = np.arange(0, 3.0, 1 / RATE)
    gain = 1.08
    result = compare_signals(sig(t, gain * transient(t, delay), 'a'), sig(t, transient(t), 'b'))
    assert result.lag_s == pytest.approx(delay, abs=0.05 / RATE)     # 5 % of a sample
    assert result.weighted_rms_ratio == pytest.approx(gain, rel=1e-4)
    assert result.gain_least_squares == pytest.approx(gain, rel=1e-4)
    assert result.correlation == pytest.approx(1.0, abs=1e-6)
    assert result.figures_a.rms_m_s2 == pytest.approx(gain * result.figures_b.rms_m_s2, rel=1e-4)


def test_no_align_keeps_the_delay():
    t = np.arange(0, 3.0, 1 / RATE)
    result = compare_signals(sig(t, transient(t, 0.03)), sig(t, transient(t)), align=False)
    assert not result.aligned and result.lag_s == 0.0
    assert result.correlation < 0.9


def test_different_rates_resample_to_the_lower_one():
    t_a = np.arange(0, 3.0, 1 / 4000.0)
    t_b = np.arange(0, 3.0, 1 / RATE)
    result = compare_signals(sig(t_a, 0.9 * transient(t_a, 0.0125)), sig(t_b, transient(t_b)))
    assert result.rate_hz == pytest.approx(RATE)
    assert result.a.sample_rate_hz == pytest.approx(4000.0)
    assert result.lag_s == pytest.approx(0.0125, abs=0.05 / RATE)
    assert result.weighted_rms_ratio == pytest.approx(0.9, rel=1e-3)


def test_given_rate():
    t = np.arange(0, 3.0, 1 / RATE)
    result = compare_signals(sig(t, transient(t)), sig(t, transient(t)), rate_hz=500.0)
    assert result.rate_hz == 500.0
    assert np.allclose(np.diff(result.time), 1 / 500.0)


def test_disjoint_stamps_line_up_the_starts():
    t = np.arange(0, 3.0, 1 / RATE)
    epoch = 1.7e9
    result = compare_signals(sig(epoch + t, transient(t, 0.02)), sig(t, transient(t)))
    assert result.stamp_alignment == 'start'
    assert result.stamp_offset_s == pytest.approx(epoch)
    assert result.lag_s == pytest.approx(0.02, abs=1e-4)
    with pytest.raises(CompareError, match='overlap'):
        compare_signals(sig(epoch + t, transient(t)), sig(t, transient(t)), stamps='absolute')


def test_partial_overlap_uses_the_common_interval():
    t = np.arange(0, 3.0, 1 / RATE)
    result = compare_signals(sig(t + 0.5, transient(t)), sig(t, transient(t)), align=False,
                             stamps='absolute')
    assert result.start_s == pytest.approx(0.5) and result.end_s == pytest.approx(2.999)


def test_overlapping_stamps_are_no_clock_unless_the_sources_say_so():
    """A starts 1 s after B on its stamps, but nothing says they share a clock: the first
    samples are lined up and the content gives the lag (0.02 s), not the stamps (1.02 s).
    """
    t = np.arange(0, 3.0, 1 / RATE)
    a, b = transient(t, 0.02), transient(t)
    unknown = compare_signals(sig(t + 1.0, a), sig(t, b))
    assert unknown.stamp_alignment == 'start' and 'no clock' in unknown.stamp_reason
    assert unknown.stamp_offset_s == pytest.approx(1.0)
    assert unknown.lag_s == pytest.approx(0.02, abs=0.05 / RATE)
    shared = compare_signals(sig(t + 1.0, a, clock='run 7'), sig(t, b, clock='run 7'))
    assert shared.stamp_alignment == 'absolute' and shared.stamp_offset_s == 0.0
    assert shared.lag_s == pytest.approx(1.02, abs=0.05 / RATE)
    # one clock, but disjoint stamp ranges: nothing to compare on it, so the starts
    apart = compare_signals(sig(t + 10.0, a, clock='run 7'), sig(t, b, clock='run 7'))
    assert apart.stamp_alignment == 'start' and 'do not overlap' in apart.stamp_reason
    assert apart.lag_s == pytest.approx(0.02, abs=0.05 / RATE)


def test_no_align_is_confident_only_on_a_known_clock():
    t = np.arange(0, 3.0, 1 / RATE)
    x = transient(t)
    assert not compare_signals(sig(t, x), sig(t, x), align=False).alignment_confident
    for result in (compare_signals(sig(t, x, clock='c'), sig(t, x, clock='c'), align=False),
                   compare_signals(sig(t, x), sig(t, x), align=False, stamps='start')):
        assert result.alignment_confident and '--no-align' in result.alignment_reason


def doublet(t, centre, width=0.05):
    """Zero-mean pulse: one positive correlation peak with itself, no side peaks."""
    s = (t - centre) / width
    return s * np.exp(-s ** 2)


@pytest.mark.parametrize('echo', [0.5, 0.95])
def test_peak_correlation_and_ratio_to_an_echo(echo):
    """B = pulse + echo * pulse D later, A = the pulse: the Pearson correlation is
    1 / sqrt(1 + echo^2) at lag 0 and echo / sqrt(1 + echo^2) at lag -D, ratio 1 / echo.
    """
    t = np.arange(0, 4.0, 1 / RATE)
    spacing = 0.8
    a = doublet(t, 1.5)
    b = doublet(t, 1.5) + echo * doublet(t, 1.5 + spacing)
    estimate = estimate_lag(a, b, RATE)
    assert estimate.lag_s == pytest.approx(0.0, abs=0.05 / RATE)
    assert estimate.peak_correlation == pytest.approx(1 / math.hypot(1, echo), rel=1e-3)
    assert estimate.peak_ratio == pytest.approx(1 / echo, rel=1e-3)
    assert estimate.next_peak_lag_s == pytest.approx(-spacing, abs=1.0 / RATE)
    confident, reason = estimate.judge()
    assert confident == (1 / echo >= MIN_PEAK_RATIO)
    assert confident or 'ambiguous' in reason


def test_a_tone_is_ambiguous_unless_the_search_is_narrowed():
    t = np.arange(0, 10.0, 1 / RATE)
    tone = lambda delay: np.sin(2 * np.pi * 2.0 * (t - delay))   # noqa: E731
    free = compare_signals(sig(t, tone(0.01)), sig(t, tone(0.0)))
    assert not free.alignment_confident and 'ambiguous' in free.alignment_reason
    assert free.alignment_peak_ratio == pytest.approx(1.0, abs=0.01)
    # within a quarter period of 0 the tone has one peak only
    narrow = compare_signals(sig(t, tone(0.01)), sig(t, tone(0.0)), max_lag_s=0.1)
    assert narrow.alignment_confident and narrow.lag_s == pytest.approx(0.01, abs=0.05 / RATE)


def test_unrelated_noise_is_not_confidently_aligned():
    rng = np.random.default_rng(5)
    sos = signal.butter(4, [0.5, 30.0], btype='bandpass', output='sos', fs=RATE)
    t = np.arange(0, 10.0, 1 / RATE)
    a, b = (signal.sosfilt(sos, rng.standard_normal(t.size)) for _ in range(2))
    result = compare_signals(sig(t, a), sig(t, b))
    assert not result.alignment_confident
    assert result.lag_correlation < MIN_PEAK_CORRELATION
    assert 'correlation' in result.alignment_reason


def test_parabolic_offset_of_a_parabola():
    vertex = 0.3
    left, centre, right = (-(x - vertex) ** 2 for x in (-1.0, 0.0, 1.0))
    assert parabolic_offset(left, centre, right) == pytest.approx(vertex)


def test_lag_search_limit_is_reported():
    t = np.arange(0, 3.0, 1 / RATE)
    def pulse(delay):   # zero-mean doublet: one positive correlation peak, no side peaks
        s = (t - 1.5 - delay) / 0.1
        return s * np.exp(-s ** 2)
    limited = estimate_lag(pulse(0.3), pulse(0.0), RATE, max_lag_s=0.1)
    assert limited.at_search_limit and abs(limited.lag_s) == pytest.approx(0.1)
    assert not limited.judge(0.1)[0] and '--max-lag-s' in limited.judge(0.1)[1]
    free = estimate_lag(pulse(0.3), pulse(0.0), RATE, max_lag_s=None)
    assert not free.at_search_limit and free.lag_s == pytest.approx(0.3, abs=1e-5)
    assert free.judge()[0]


def test_records_of_different_lengths_and_starts():
    """A is a 2 s piece of the 3 s B, cut 0.7 s in: the lag is found at any offset."""
    t = np.arange(0, 3.0, 1 / RATE)
    b = transient(t)
    piece = slice(700, 2700)
    estimate = estimate_lag(0.5 * b[piece], b, RATE)
    assert estimate.lag_s == pytest.approx(-0.7, abs=0.05 / RATE)
    assert estimate.peak_correlation == pytest.approx(1.0, abs=1e-9)
    result = compare_signals(sig(t[piece] + 50.0, 0.5 * b[piece]), sig(t, b))
    assert result.stamp_alignment == 'start'      # first samples lined up, then A leads by 0.7 s
    assert result.lag_s == pytest.approx(-0.7, abs=0.05 / RATE)
    assert result.start_s == pytest.approx(0.7) and result.sample_count == 2000
    assert result.weighted_rms_ratio == pytest.approx(0.5, rel=1e-3)


def test_highpass_phase_lead_biases_the_lag_unless_b_is_filtered_too():
    """A = HP(b) delayed by d. For a steady tone at f a first-order high-pass at f_c leads by
    atan(f_c / f) / (2 pi f), so the raw lag is d minus that lead.
    """
    t = np.arange(0, 20.0, 1 / RATE)
    f, cutoff, delay = 2.0, 0.5, 0.010
    sos = signal.butter(1, cutoff, btype='highpass', output='sos', fs=RATE)
    a = signal.sosfilt(sos, np.sin(2 * np.pi * f * (t - delay)))
    b = np.sin(2 * np.pi * f * t)
    lead = math.atan(cutoff / f) / (2 * math.pi * f)
    raw = compare_signals(sig(t, a), sig(t, b), max_lag_s=0.1)
    assert raw.lag_s == pytest.approx(delay - lead, abs=1e-3)
    fixed = compare_signals(sig(t, a), sig(t, b), max_lag_s=0.1, highpass_b_hz=cutoff)
    assert fixed.lag_s == pytest.approx(delay, abs=0.05 / RATE)
    assert fixed.highpass_b_hz == cutoff


def test_apply_highpass_magnitude():
    t = np.arange(0, 20.0, 1 / RATE)
    f, cutoff = 2.0, 0.5
    out = apply_highpass(sig(t, np.sin(2 * np.pi * f * t)), cutoff, 1).accel
    steady = out[t > 5.0]                         # transient (tau = 0.32 s) gone
    expected = f / math.hypot(f, cutoff) / math.sqrt(2)
    assert np.sqrt(np.mean(steady ** 2)) == pytest.approx(expected, rel=2e-3)


def test_to_dict_keys():
    t = np.arange(0, 3.0, 1 / RATE)
    d = compare_signals(sig(t, 2 * transient(t, 0.01)), sig(t, transient(t))).to_dict()
    assert d['weighted_rms_ratio'] == pytest.approx(2.0, rel=1e-4)
    assert d['lag_s'] == pytest.approx(0.01, abs=1e-4)
    for key in ('correlation', 'difference_rms', 'figures_a', 'figures_b', 'psd', 'rate_hz'):
        assert key in d
    assert tuple(d['figures_a']) == tuple(d['figures_b']) == FIGURE_KEYS
    assert len(d['psd']['frequency_hz']) == len(d['psd']['a']) == len(d['psd']['b'])


def test_psd_of_a_tone_peaks_at_its_frequency():
    t = np.arange(0, 8.0, 1 / RATE)
    x = np.sin(2 * np.pi * 12.0 * t)
    spectra = compare_signals(sig(t, x), sig(t, x)).spectra
    assert spectra.frequency_hz[np.argmax(spectra.a)] == pytest.approx(12.0, abs=1.0)
    df = spectra.frequency_hz[1] - spectra.frequency_hz[0]
    assert np.sum(spectra.b) * df == pytest.approx(0.5, rel=0.02)    # Parseval: A^2 / 2


def test_read_text_one_column_with_rate_in_header(tmp_path):
    path = tmp_path / 'rec.txt'
    path.write_text('SYNTHETIC test file\n# sample_rate_hz: 200\n# start_time_s: 1.5\n'
                    '0.1\n0.2\n-0.3\n0.4\n')
    s = read_text_signal(path)
    assert np.allclose(s.time, 1.5 + np.arange(4) / 200.0)
    assert np.allclose(s.accel, [0.1, 0.2, -0.3, 0.4])


def test_read_csv_time_accel(tmp_path):
    path = tmp_path / 'rec.csv'
    path.write_text('time_s,accel_m_s2\n0.0,1\n0.01,2\n0.02,3\n')
    s = read_text_signal(path)
    assert np.allclose(s.time, [0, 0.01, 0.02]) and np.allclose(s.accel, [1, 2, 3])
    assert s.sample_rate == pytest.approx(100.0)


def test_read_text_errors_name_the_file(tmp_path):
    path = tmp_path / 'norate.txt'
    path.write_text('0.1\n0.2\n0.3\n')
    with pytest.raises(SignalSourceError, match='norate.txt.*sample rate'):
        read_text_signal(path)
    assert read_text_signal(path, sample_rate=10.0).time[-1] == pytest.approx(0.2)
    empty = tmp_path / 'empty.txt'
    empty.write_text('header only\n')
    with pytest.raises(SignalSourceError, match='empty.txt'):
        read_text_signal(empty)
    with pytest.raises(SignalSourceError, match='increase'):
        AccelerationSignal([0.0, 0.0, 1.0], [1.0, 2.0, 3.0], source='dup')
