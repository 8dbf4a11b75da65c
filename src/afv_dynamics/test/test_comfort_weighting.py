"""Weighting filters against the published ISO factors and a direct evaluation of Annex A."""
import csv
import json
import math
import os
from pathlib import Path

import numpy as np
import pytest
from scipy import signal

from afv_dynamics.comfort import (
    WEIGHTING_NAMES,
    ComfortError,
    analog_zpk,
    apply_weighting,
    minimum_sample_rate,
    weighting_response,
    weighting_sos,
)

REFERENCE = Path(os.environ.get('AFV_ISO_REFERENCE', Path(__file__).parent / 'data' / 'iso'))

# ISO 2631-1 Annex A table, transcribed again here (not imported) for the direct formula.
ANNEX_A = {  # f1, f2, f3, f4, Q4, f5, Q5, f6, Q6
    'Wk': (0.4, 100, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),
    'Wd': (0.4, 100, 2.0, 2.0, 0.63, math.inf, 1, math.inf, 1),
    'Wf': (0.08, 0.63, math.inf, 0.25, 0.86, 0.0625, 0.80, 0.10, 0.80),
    'Wc': (0.4, 100, 8.0, 8.0, 0.63, math.inf, 1, math.inf, 1),
    'We': (0.4, 100, 1.0, 1.0, 0.63, math.inf, 1, math.inf, 1),
    'Wj': (0.4, 100, math.inf, math.inf, 1, 3.75, 0.91, 5.32, 0.91),
}


def _reads(name):
    with open(REFERENCE / name, newline='') as handle:
        return list(csv.DictReader(handle))


def annex_a_formula(name, freq_hz):
    """H(p) written exactly as ISO 2631-1 Annex A prints it (1/inf -> 0)."""
    f1, f2, f3, f4, q4, f5, q5, f6, q6 = ANNEX_A[name]
    p = 2j * np.pi * np.asarray(freq_hz, dtype=float)
    w1, w2, w3, w4, w5, w6 = (2 * np.pi * f for f in (f1, f2, f3, f4, f5, f6))
    high = 1 / (1 + np.sqrt(2) * w1 / p + (w1 / p) ** 2)
    low = 1 / (1 + np.sqrt(2) * p / w2 + (p / w2) ** 2)
    transition = (1 + p / w3) / (1 + p / (q4 * w4) + (p / w4) ** 2)
    if math.isinf(f5):
        step = 1.0
    else:
        step = ((1 + p / (q5 * w5) + (p / w5) ** 2) / (1 + p / (q6 * w6) + (p / w6) ** 2)
                * (w5 / w6) ** 2)
    return high * low * transition * step


@pytest.mark.parametrize('name', sorted(ANNEX_A))
def test_response_equals_annex_a_formula(name):
    freq = np.geomspace(0.01, 1000, 400)
    np.testing.assert_allclose(weighting_response(name, freq), annex_a_formula(name, freq),
                               rtol=1e-9)


@pytest.mark.parametrize('name', ['Wk', 'Wd'])
def test_magnitude_matches_iso8041_annex_b(name):
    rows = _reads('iso2631_weights_crosscheck.csv')
    freq = np.array([float(row['freq_exact_hz']) for row in rows])
    expected = np.array([float(row[f'{name}_iso8041_annexB']) for row in rows])
    np.testing.assert_allclose(np.abs(weighting_response(name, freq)), expected, rtol=1e-3)


@pytest.mark.parametrize('name, tolerance', [('Wk', 3e-3), ('Wd', 7e-3)])
def test_magnitude_matches_iso2631_table3_at_nominal_frequencies(name, tolerance):
    rows = _reads('iso2631_weights.csv')
    freq = np.array([float(row['freq_hz']) for row in rows])
    expected = np.array([float(row[name]) for row in rows])
    keep = ~((name == 'Wd') & (freq == 10.0))  # the Wd 10 Hz misprint, next test
    np.testing.assert_allclose(np.abs(weighting_response(name, freq[keep])), expected[keep],
                               rtol=tolerance)


def test_wd_at_10_hz_is_the_analogue_value_not_the_table3_misprint():
    (row,) = [r for r in _reads('iso2631_weights.csv') if float(r['freq_hz']) == 10.0]
    value = abs(weighting_response('Wd', 10.0))
    assert value == pytest.approx(0.2017, rel=1e-3)  # ISO 8041-1 Annex B
    assert abs(value / float(row['Wd']) - 1) > 0.04  # Table 3 prints 0.212


@pytest.mark.parametrize('name, omega, expected', [
    ('Wk', 100.0, 0.7718), ('Wd', 100.0, 0.1261), ('Wf', 2.5, 0.3888)])
def test_iso8041_table1_reference_factors(name, omega, expected):
    assert abs(weighting_response(name, omega / (2 * np.pi))) == pytest.approx(expected,
                                                                                abs=6e-5)


@pytest.mark.parametrize('name', ['Wk', 'Wd', 'Wf'])
def test_overall_zpk_matches_rational_form_in_json(name):
    reference = json.loads((REFERENCE / 'iso2631_analog_tf.json').read_text())[name]
    freq = np.geomspace(0.02, 400, 200)
    omega = 2 * np.pi * freq
    expected = signal.freqs(reference['num_s_desc'], reference['den_s_desc'], worN=omega)[1]
    got = signal.freqs_zpk(*analog_zpk(name), worN=omega)[1]
    np.testing.assert_allclose(got, expected, rtol=1e-6)


@pytest.mark.parametrize('name', ['Wk', 'Wd'])
def test_digital_magnitude_at_1khz_within_iso8041_table5_tolerance(name):
    freq = 10.0 ** (np.arange(-2, 19) / 10)  # third-octave centres 0.63..63 Hz
    digital = np.abs(signal.sosfreqz(weighting_sos(name, 1000.0), worN=freq, fs=1000.0)[1])
    analogue = np.abs(annex_a_formula(name, freq))
    ratio = digital / analogue
    assert np.all(ratio <= 1.12) and np.all(ratio >= 0.89), ratio


def test_apply_weighting_starts_from_rest_and_resumes_from_state():
    rng = np.random.default_rng(3)
    accel = rng.standard_normal(3000)
    whole = apply_weighting('Wk', accel, 1000.0)
    zi = np.zeros((weighting_sos('Wk', 1000.0).shape[0], 2))
    first, state = apply_weighting('Wk', accel[:1234], 1000.0, zi=zi)
    second, _ = apply_weighting('Wk', accel[1234:], 1000.0, zi=state)
    np.testing.assert_array_equal(np.concatenate([first, second]), whole)
    # From rest: an impulse response starts at the first sample, nothing before it.
    impulse = apply_weighting('Wd', np.r_[np.zeros(10), 1.0, np.zeros(10)], 1000.0)
    assert np.all(impulse[:10] == 0.0) and impulse[10] != 0.0


def test_low_sample_rate_raises_with_the_minimum():
    assert minimum_sample_rate('Wk') == 500.0
    with pytest.raises(ComfortError, match='500'):
        weighting_sos('Wk', 200.0)
    with pytest.raises(ComfortError):
        weighting_sos('Wd', -1.0)
    weighting_sos('Wf', 50.0)  # motion-sickness band: f2 = 0.63 Hz, far lower rates are fine


def test_unknown_weighting_names_the_choices():
    with pytest.raises(ComfortError, match='Wk'):
        weighting_response('Wz', 1.0)
    assert isinstance(ComfortError('x'), ValueError)
    assert {'Wk', 'Wd', 'Wf', 'Wc', 'We', 'Wj'} <= set(WEIGHTING_NAMES)
    np.testing.assert_array_equal(weighting_response('wk', [1.0]), weighting_response('Wk', [1.0]))
