"""Live: the DAQ replay beside the simulated ride, compared at the end (issue 4).

The shipped recording is SYNTHETIC (bags/synthetic_paper_track/truth.json): the model's
seat acceleration delayed by 25 ms, gained by 1.08 and high-passed at 0.5 Hz by a piezo
sensor model. Without undoing the high-pass, its phase lead shortens the apparent delay
(about 11 ms at the track's 2.8 Hz) and lowers the weighted r.m.s. ratio a little.
"""
import json
from pathlib import Path

import pytest

from afv_ride.cli.main import main

SAMPLE = Path(__file__).resolve().parents[1] / 'bags' / 'synthetic_paper_track'


def test_ride_with_live_replay_reports_the_comparison(capsys, tmp_path):
    truth = json.loads((SAMPLE / 'truth.json').read_text())
    argv = ['ride', '--duration', '3', '--record', str(tmp_path / 'live'),
            '--compare-with', str(SAMPLE / 'bag'), '--json']
    assert main(argv) == 0
    result = json.loads(capsys.readouterr().out)
    comparison = result['comparison']
    assert result['recorded_messages']['/daq/seat/imu'] == 3000
    # A = simulation, B = recording: the recording lags, so A "lags" by minus the delay.
    assert -truth['delay_s'] - 0.005 < comparison['lag_s'] < -truth['delay_s'] + 0.02
    assert comparison['weighted_rms_ratio'] == pytest.approx(1 / truth['gain'], rel=0.05)
    assert comparison['correlation'] > 0.95
