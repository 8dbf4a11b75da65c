"""Vertical absorbed power (as implemented in Chrono) against the reference K(f) table."""
import csv
import os
from pathlib import Path

import numpy as np
import pytest

from afv_dynamics.comfort import absorbed_power_response, absorbed_power_vertical

REFERENCE = Path(os.environ.get('AFV_ISO_REFERENCE', Path(__file__).parent / 'data' / 'iso'))
TABLE = REFERENCE / 'absorbed_power_vertical_chrono.csv'


def _table():
    with open(TABLE, newline='') as handle:
        rows = list(csv.DictReader(handle))
    freq = np.array([float(row['freq_hz']) for row in rows])
    coefficient = np.array([float(row['K_W_per_(m/s2)^2']) for row in rows])
    return freq, coefficient


def test_coefficient_matches_table():
    freq, coefficient = _table()
    np.testing.assert_allclose(np.abs(absorbed_power_response(freq)) ** 2, coefficient,
                               rtol=1e-3)


@pytest.mark.parametrize('freq_hz', [2.0, 5.0])
def test_time_domain_sine_gives_k_times_mean_square(freq_hz):
    freq, coefficient = _table()
    (index,) = np.flatnonzero(freq == freq_hz)
    fs, amplitude = 1000.0, 1.2
    t = np.arange(round(40.0 * fs)) / fs
    accel = amplitude * np.sin(2 * np.pi * freq_hz * t)
    # Drop the first 10 s: the filter starts from rest.
    power = absorbed_power_vertical(accel, fs) * 40.0 - absorbed_power_vertical(
        accel[:round(10.0 * fs)], fs) * 10.0
    assert power / 30.0 == pytest.approx(coefficient[index] * amplitude ** 2 / 2, rel=0.01)
