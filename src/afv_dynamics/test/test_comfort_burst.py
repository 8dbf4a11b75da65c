"""ISO 8041-1:2017 Table 8 saw-tooth burst indications (r.m.s., VDV, MTVV).

Signal construction (README §1.3; where the text leaves a choice, what is used and why):

* saw-tooth of amplitude +/-1 m/s^2 at 100 rad/s (period 2 pi / 100 s), fs = 5 kHz, 60 s;
* each cycle starts at the upward zero crossing of the rising ramp: 0 -> +1 (ramp),
  jump to -1, ramp back to 0, i.e. ``scipy.signal.sawtooth(100 t + pi)``. Starting the
  burst on the jump or at the ramp's -1 instead misses the table by 10-60 %, so the
  oracle discriminates the convention;
* bursts of n whole cycles start at 1 s and repeat every 10 s (6 bursts); the
  continuous signal starts at t = 0 with the same phase;
* weighted with ``apply_weighting`` from rest (zero initial state, not circular);
* MTVV with tau = 1 s, linear and exponential running r.m.s.

The table allows 10 % (12 % for VDV); a correct implementation lands within 0.4 % for Wk.
Wd with 2..8 cycles comes out about 1 % low, so the assertion is 2 %.
"""
import csv
import os
from pathlib import Path

import numpy as np
import pytest
from scipy import signal

from afv_dynamics.comfort import apply_weighting, mtvv, rms, vdv

REFERENCE = Path(os.environ.get('AFV_ISO_REFERENCE', Path(__file__).parent / 'data' / 'iso'))
ORACLE = REFERENCE / 'iso8041_table8_burst_oracle.csv'

FS = 5000.0
DURATION = 60.0
OMEGA = 100.0  # rad/s
TOLERANCE = 0.02


def burst_signal(cycles: str) -> np.ndarray:
    t = np.arange(round(DURATION * FS)) / FS
    if cycles == 'continuous':
        return signal.sawtooth(OMEGA * t + np.pi)
    local = (t - 1.0) % 10.0
    inside = (t >= 1.0) & (local < int(cycles) * 2 * np.pi / OMEGA)
    return np.where(inside, signal.sawtooth(OMEGA * local + np.pi), 0.0)


def _rows():
    if not ORACLE.is_file():
        return []
    with open(ORACLE, newline='') as handle:
        return [pytest.param(row, id=f"{row['weighting']}-{row['cycles_per_burst']}")
                for row in csv.DictReader(handle)]


@pytest.mark.parametrize('row', _rows())
def test_table8_burst_indications(row):
    weighted = apply_weighting(row['weighting'], burst_signal(row['cycles_per_burst']), FS)
    got = {
        'rms_m/s2': rms(weighted),
        'VDV_m/s1.75': vdv(weighted, FS),
        'MTVV_linear_1s': mtvv(weighted, FS, 1.0, 'linear'),
        'MTVV_exponential_1s': mtvv(weighted, FS, 1.0, 'exponential'),
    }
    for key, value in got.items():
        assert value == pytest.approx(float(row[key]), rel=TOLERANCE), key
