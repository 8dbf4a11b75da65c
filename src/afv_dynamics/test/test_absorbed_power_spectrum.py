"""Absorbed power from a spectrum against the reference table and against records."""
import csv
import os
from pathlib import Path

import numpy as np
import pytest
from scipy import signal

from afv_dynamics.comfort import (
    ComfortError,
    absorbed_power_coefficient,
    absorbed_power_from_spectrum,
    absorbed_power_vertical,
)

REFERENCE = Path(os.environ.get('AFV_ISO_REFERENCE', Path(__file__).parent / 'data' / 'iso'))
TABLE = REFERENCE / 'absorbed_power_vertical_chrono.csv'


def _table():
    with open(TABLE, newline='') as handle:
        rows = list(csv.DictReader(handle))
    return {key: np.array([float(row[key]) for row in rows]) for key in rows[0]}


def test_the_table_levels_give_six_watts():
    """Each row's r.m.s. level for 6 W (m/s^2 and g), as sinusoids of amplitude sqrt(2) rms."""
    table = _table()
    for column, scale in (('a_rms_for_6W_m/s2', 1.0), ('a_rms_for_6W_g', 9.80665)):
        amplitude = np.sqrt(2.0) * table[column] * scale
        power = [absorbed_power_from_spectrum([f], [a], kind='amplitude')
                 for f, a in zip(table['freq_hz'], amplitude, strict=True)]
        np.testing.assert_allclose(power, 6.0, rtol=2e-3)   # the table's 4-5 digits
    np.testing.assert_allclose(absorbed_power_coefficient(table['freq_hz']) * 0.3048 ** 2,
                               table['K_W_per_(ft/s2)^2'], rtol=1e-3)


def test_records_give_the_table_coefficient_at_every_row():
    """Time domain: a sine of amplitude A at f gives K(f) A^2 / 2 once the filter settled."""
    table = _table()
    # fs high enough that the bilinear filter's frequency warping stays < 1e-3 at 80 Hz.
    fs, amplitude, settle, span = 8000.0, 1.5, 10.0, 20.0
    t = np.arange(round((settle + span) * fs)) / fs
    head = round(settle * fs)
    for f, k in zip(table['freq_hz'], table['K_W_per_(m/s2)^2'], strict=True):
        span_f = np.floor(span * f) / f          # whole periods after the settling part
        n = head + round(span_f * fs)
        accel = amplitude * np.sin(2 * np.pi * f * t[:n])
        power = (absorbed_power_vertical(accel, fs) * n
                 - absorbed_power_vertical(accel[:head], fs) * head) / (n - head)
        assert power == pytest.approx(k * amplitude ** 2 / 2, rel=3e-3), f


def test_a_long_random_record_agrees_with_its_spectrum():
    """Gaussian noise shaped by a known filter: time domain vs integral K(f) S(f) df.

    The record's mean square is an estimate with relative standard error
    eps = sqrt(integral S_y^2 df / (T (integral S_y df)^2)) (S_y = K S, the PSD of the
    absorbed-power filter's output; Bendat & Piersol's 1/sqrt(B T) for a general band):
    the tolerance is 4 eps.
    """
    fs, duration, settle = 1000.0, 600.0, 10.0
    rng = np.random.default_rng(8)
    sigma = 3.0
    sos = signal.butter(4, [0.8, 25.0], btype='band', fs=fs, output='sos')
    noise = rng.normal(0.0, sigma, round((duration + settle) * fs))
    accel = signal.sosfilt(sos, noise)
    freq = np.linspace(0.0, fs / 2, 200_001)
    _, response = signal.sosfreqz(sos, worN=freq, fs=fs)
    psd = 2.0 * sigma ** 2 / fs * np.abs(response) ** 2      # one-sided PSD of the record
    expected = absorbed_power_from_spectrum(freq, psd)
    head = round(settle * fs)
    n = accel.size
    measured = (absorbed_power_vertical(accel, fs) * n
                - absorbed_power_vertical(accel[:head], fs) * head) / (n - head)
    output_psd = absorbed_power_coefficient(freq) * psd
    eps = np.sqrt(np.trapezoid(output_psd ** 2, freq)
                  / (duration * np.trapezoid(output_psd, freq) ** 2))
    assert eps < 0.02
    assert measured == pytest.approx(expected, rel=4 * eps)


def test_leading_axes_and_bad_spectra():
    freq = np.linspace(1.0, 10.0, 50)
    psd = np.vstack([np.ones(50), 4 * np.ones(50)])
    power = absorbed_power_from_spectrum(freq, psd)
    assert power.shape == (2,) and power[1] == pytest.approx(4 * power[0])
    with pytest.raises(ComfortError, match='negative'):
        absorbed_power_from_spectrum(freq, -np.ones(50))
    with pytest.raises(ComfortError, match='increasing'):
        absorbed_power_from_spectrum(freq[::-1], np.ones(50))
    with pytest.raises(ComfortError, match='unknown'):
        absorbed_power_from_spectrum(freq, np.ones(50), kind='dB')
