"""absorbed_power_w of the figures: records (time domain) and spectra (frequency domain)
against the reference K(f) table (Chrono's filter, absorbed_power_vertical_chrono.csv), and
against each other on a stationary random record.
"""
import csv
import os
from pathlib import Path

import numpy as np
import pytest
from scipy import signal

from afv_dynamics.comfort import (
    SignalFiguresAccumulator,
    absorbed_power_coefficient,
    signal_figures,
    spectrum_figures,
    weighting_response,
)

REFERENCE = Path(os.environ.get('AFV_ISO_REFERENCE', Path(__file__).parent / 'data' / 'iso'))
TABLE = REFERENCE / 'absorbed_power_vertical_chrono.csv'
STANDARD_GRAVITY = 9.80665


def _table():
    with open(TABLE, newline='') as handle:
        rows = list(csv.DictReader(handle))
    return {key: np.array([float(row[key]) for row in rows]) for key in rows[0]}


def test_records_at_the_table_levels_give_six_watts():
    """A sine at each row's r.m.s. level for 6 W (the table's g column), fed block by block:
    the average over whole periods after the filter settled is 6 W.

    The settled average is taken from two readings of one accumulator (after the settling
    part and at the end), so the start from rest drops out.
    """
    table = _table()
    # fs high enough that the bilinear filter's frequency warping stays < 1e-3 at 80 Hz.
    fs, settle = 8000.0, 2.0
    head = round(settle * fs)
    for f, level_g in zip(table['freq_hz'], table['a_rms_for_6W_g'], strict=True):
        amplitude = np.sqrt(2.0) * level_g * STANDARD_GRAVITY
        n = head + round(np.ceil(8.0 * f) / f * fs)      # whole periods after the head
        accel = amplitude * np.sin(2 * np.pi * f * np.arange(n) / fs)
        accumulator = SignalFiguresAccumulator(fs, 'Wk')
        accumulator.update(accel[:head])
        power_head = accumulator.figures().absorbed_power_w
        accumulator.update(accel[head:])
        power_all = accumulator.figures().absorbed_power_w
        settled = (power_all * n - power_head * head) / (n - head)
        assert settled == pytest.approx(6.0, rel=3e-3), f     # the table's 4-5 digits


def test_one_call_figures_of_a_sine_follow_the_table_coefficient():
    """signal_figures on a long record: K(f) A^2 / 2 within the start-up share (< 0.5 %)."""
    table = _table()
    fs, amplitude, duration = 4000.0, 1.2, 60.0
    t = np.arange(round(duration * fs)) / fs
    for f in (2.0, 4.0, 8.0):
        (index,) = np.flatnonzero(table['freq_hz'] == f)
        power = signal_figures(amplitude * np.sin(2 * np.pi * f * t), fs).absorbed_power_w
        expected = table['K_W_per_(m/s2)^2'][index] * amplitude ** 2 / 2
        assert power == pytest.approx(expected, rel=5e-3), f


def test_spectra_give_the_table_coefficient():
    """A narrow-band PSD of area A^2/2 around each row's frequency: absorbed_power_w is
    K(f) A^2 / 2, r.m.s. is A/sqrt(2), a_w is |Wk(f)| A/sqrt(2).
    """
    table = _table()
    amplitude = 2.0
    for f, k in zip(table['freq_hz'], table['K_W_per_(m/s2)^2'], strict=True):
        width = 1e-4 * f
        freq = np.linspace(f - width / 2, f + width / 2, 101)
        psd = np.full(freq.size, amplitude ** 2 / 2 / width)
        figures = spectrum_figures(freq, psd)
        assert figures['absorbed_power_w'] == pytest.approx(k * amplitude ** 2 / 2, rel=2e-3), f
        assert figures['rms_m_s2'] == pytest.approx(amplitude / np.sqrt(2), rel=1e-9)
        gain = abs(complex(weighting_response('Wk', np.array([f]))[0]))
        assert figures['weighted_rms_m_s2'] == pytest.approx(gain * amplitude / np.sqrt(2),
                                                             rel=1e-6)
        assert figures['weighting'] == 'Wk'


def test_a_stationary_random_record_agrees_with_its_spectrum():
    """Band-limited Gaussian noise: time-domain absorbed_power_w of the record vs the
    spectrum-based one of its exact PSD, within 4 standard errors of the record's mean
    square, eps = sqrt(integral S_y^2 df / (T (integral S_y df)^2)) with S_y = K S (the
    output PSD of the absorbed-power filter; Bendat & Piersol's 1/sqrt(B T)). a_w the same
    way with S_y = |Wk|^2 S.
    """
    fs, duration, settle = 1000.0, 400.0, 5.0
    rng = np.random.default_rng(21)
    sigma = 2.0
    sos = signal.butter(4, [1.0, 30.0], btype='band', fs=fs, output='sos')
    accel = signal.sosfilt(sos, rng.normal(0.0, sigma, round((duration + settle) * fs)))
    accel = accel[round(settle * fs):]               # the shaping filter's start-up
    freq = np.linspace(0.0, fs / 2, 100_001)
    _, response = signal.sosfreqz(sos, worN=freq, fs=fs)
    psd = 2.0 * sigma ** 2 / fs * np.abs(response) ** 2      # one-sided PSD of the record
    spectral = spectrum_figures(freq, psd)
    record = signal_figures(accel, fs)
    for key, gain in (('absorbed_power_w', absorbed_power_coefficient(freq)),
                      ('weighted_rms_m_s2', np.abs(weighting_response('Wk', freq)) ** 2),
                      ('rms_m_s2', np.ones_like(freq))):
        output_psd = gain * psd
        eps = np.sqrt(np.trapezoid(output_psd ** 2, freq)
                      / (duration * np.trapezoid(output_psd, freq) ** 2))
        assert eps < 0.03, key
        # a mean square for the power, a root mean square (half the relative error) else
        power = 1.0 if key == 'absorbed_power_w' else 2.0
        assert record.to_dict()[key] ** power == pytest.approx(spectral[key] ** power,
                                                               rel=4 * eps), key
