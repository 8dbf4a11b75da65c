"""Live: the DAQ replay beside the simulated ride, compared at the end (issue 4).

The shipped recording is SYNTHETIC (bags/synthetic_paper_track/truth.json): the model's
seat acceleration delayed by 25 ms, gained by 1.08 and high-passed at 0.5 Hz by a piezo
sensor model. Without the same high-pass on the model, its phase lead shortens the
apparent delay (about 11 ms at the track's 2.8 Hz) and lowers the weighted r.m.s. ratio.
"""
import json
from pathlib import Path

import numpy as np
import pytest

from afv_ride.cli.main import main

SAMPLE = Path(__file__).resolve().parents[1] / 'bags' / 'synthetic_paper_track'


def _ride(capsys, tmp_path, *extra):
    argv = ['ride', '--duration-s', '3', '--record', str(tmp_path / 'live'),
            '--compare-with', str(SAMPLE / 'bag'), '--json', *extra]
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.ros
def test_ride_with_live_replay_recovers_the_injected_delay_and_gain(capsys, tmp_path):
    truth = json.loads((SAMPLE / 'truth.json').read_text())
    result = _ride(capsys, tmp_path, '--sensor-highpass-hz', str(truth['highpass_hz']))
    comparison = result['comparison']
    assert result['recorded_messages']['/daq/seat/imu'] == 3000
    # A = recording, B = model through the sensor's high-pass.
    assert comparison['lag_s'] == pytest.approx(truth['delay_s'], abs=1e-3)
    assert comparison['weighted_rms_ratio'] == pytest.approx(truth['gain'], rel=0.01)
    assert comparison['correlation'] > 0.99


@pytest.mark.ros
def test_without_the_sensor_highpass_the_phase_lead_biases_the_lag(capsys, tmp_path):
    truth = json.loads((SAMPLE / 'truth.json').read_text())
    comparison = _ride(capsys, tmp_path)['comparison']
    # a first-order high-pass at fc leads by atan(fc / f) / (2 pi f) at the track's f = V/lambda
    f = 40 / 3.6 / 4.0
    lead = np.arctan(truth['highpass_hz'] / f) / (2 * np.pi * f)
    assert comparison['lag_s'] == pytest.approx(truth['delay_s'] - lead, abs=3e-3)
