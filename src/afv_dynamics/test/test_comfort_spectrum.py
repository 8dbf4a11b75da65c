"""Frequency-domain a_w against the time-domain weighting of the same signals."""
import math

import numpy as np
import pytest

from afv_dynamics.comfort import ComfortError, apply_weighting, rms, weighted_rms_from_spectrum

FS = 2000.0  # bilinear error < 0.5 % over 0.63..63 Hz (README §1.3)


@pytest.mark.parametrize('weighting', ['Wk', 'Wd'])
@pytest.mark.parametrize('freq', [1.0, 4.0, 8.0, 16.0, 31.5])
def test_sine_frequency_domain_equals_time_domain_steady_state(weighting, freq):
    amplitude = 1.5
    t = np.arange(round(30.0 * FS)) / FS
    weighted = apply_weighting(weighting, amplitude * np.sin(2 * np.pi * freq * t), FS)
    settle = round(10.0 * FS)  # the 0.4 Hz high-pass transient has died out by 10 s
    period = FS / freq
    steady = weighted[settle:settle + int(round(period * int((t.size - settle) / period)))]
    expected = rms(steady)
    got = weighted_rms_from_spectrum([freq], [amplitude], weighting, kind='amplitude')
    assert got == pytest.approx(expected, rel=0.01)


def test_flat_psd_unweighted_closed_form():
    freq = np.linspace(2.0, 12.0, 11)
    assert weighted_rms_from_spectrum(freq, np.full(freq.size, 0.04), None) == pytest.approx(
        math.sqrt(0.04 * 10.0), rel=1e-12)


def test_white_noise_psd_matches_time_domain():
    rng = np.random.default_rng(5)
    sigma = 0.7
    x = sigma * rng.standard_normal(round(300.0 * FS))
    time_domain = rms(apply_weighting('Wk', x, FS))
    freq = np.linspace(0.0, FS / 2, 200_001)
    one_sided_psd = np.full(freq.size, 2 * sigma ** 2 / FS)
    # Statistical scatter of a 300 s estimate of this band is about 0.5 %.
    assert weighted_rms_from_spectrum(freq, one_sided_psd, 'Wk') == pytest.approx(
        time_domain, rel=0.03)


def test_narrow_psd_equals_line_spectrum():
    freq0, amplitude = 6.3, 0.8
    freq = np.linspace(freq0 - 1e-3, freq0 + 1e-3, 41)
    psd = np.full(freq.size, amplitude ** 2 / 2 / 2e-3)
    assert weighted_rms_from_spectrum(freq, psd, 'Wk') == pytest.approx(
        weighted_rms_from_spectrum([freq0], [amplitude], 'Wk', kind='amplitude'), rel=1e-6)


def test_batched_rows_and_errors():
    freq = np.array([1.0, 5.0])
    rows = np.array([[1.0, 0.0], [0.0, 1.0]])
    got = weighted_rms_from_spectrum(freq, rows, 'Wk', kind='amplitude')
    assert got.shape == (2,)
    with pytest.raises(ComfortError, match='kind'):
        weighted_rms_from_spectrum(freq, rows, 'Wk', kind='fft')
    with pytest.raises(ComfortError, match='increasing'):
        weighted_rms_from_spectrum(freq[::-1], [1.0, 1.0], 'Wk')
    with pytest.raises(ComfortError, match='shape'):
        weighted_rms_from_spectrum(freq, [1.0, 2.0, 3.0], 'Wk')
