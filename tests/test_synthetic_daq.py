"""The shipped SYNTHETIC recording (bags/synthetic_paper_track): `afv-ride compare` of its bag
against a fresh simulation of the same run recovers the injected gain and delay.
"""
from __future__ import annotations

import importlib.util
import itertools
import json
from pathlib import Path

import numpy as np
import pytest

from afv_dynamics.model import build_model, load_preset, simulate
from afv_ride.cli.main import main
from afv_terrain.profiles import make_profile
from afv_terrain.wheels import sample_wheel_inputs, speed_from_kmh

REPO = Path(__file__).resolve().parents[1]
SAMPLE = REPO / 'bags' / 'synthetic_paper_track'
TRUTH = json.loads((SAMPLE / 'truth.json').read_text())


def fresh_simulation_csv(path: Path, rate: float, duration: float) -> Path:
    params = load_preset(TRUTH['preset'])
    profile = make_profile('paper-track', amplitude=TRUTH['amplitude_m'],
                           wavelength=TRUTH['wavelength_m'], cycles=TRUTH['cycles'])
    inputs = sample_wheel_inputs(profile, params.vehicle.wheel_positions,
                                 speed_from_kmh(TRUTH['speed_kmh']), duration, rate)
    accel = simulate(build_model(params), inputs.time, inputs.displacement,
                     inputs.velocity).output('seat.acceleration')
    np.savetxt(path, np.column_stack([inputs.time, accel]), delimiter=',',
               header='time_s,seat_accel_m_s2', comments='')
    return path


def test_shipped_files_are_labelled_synthetic_and_small():
    assert TRUTH['synthetic'] is True
    assert 'SYNTHETIC' in (SAMPLE / 'README.md').read_text()
    ascii_path = SAMPLE / TRUTH['ascii_file']
    with ascii_path.open() as handle:
        header = ''.join(itertools.islice(handle, 12))
    assert 'SYNTHETIC' in header and 'sample_rate_hz: 100000' in header
    assert ascii_path.stat().st_size < 20e6


def test_compare_recovers_injected_gain_and_delay(tmp_path, capsys):
    sim = fresh_simulation_csv(tmp_path / 'sim.csv', TRUTH['bag_rate_hz'],
                               TRUTH['record_length_s'])
    argv = ['compare', str(SAMPLE / TRUTH['bag']), str(sim), '--json',
            '--highpass-b-hz', str(TRUTH['highpass_hz']),
            '--highpass-order', str(TRUTH['highpass_order'])]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert out['a']['topic'] == TRUTH['topic']
    assert out['lag_s'] == pytest.approx(TRUTH['delay_s'], abs=1e-3)
    assert out['weighted_rms_ratio'] == pytest.approx(TRUTH['gain'], rel=0.03)
    assert out['gain_least_squares'] == pytest.approx(TRUTH['gain'], rel=0.03)


def test_generator_is_reproducible(tmp_path):
    """A short record made again with the same seed is the prefix of the shipped file."""
    spec = importlib.util.spec_from_file_location('make_synthetic_daq',
                                                  REPO / 'scripts' / 'make_synthetic_daq.py')
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    out = tmp_path / 'short'
    assert module.main(['--out', str(out), '--duration', '0.05']) == 0

    def data_lines(path, count):
        with path.open() as handle:
            rows = (line for line in handle if not line.startswith('#'))
            return list(itertools.islice(rows, count))
    fresh = data_lines(out / TRUTH['ascii_file'], 10_000)
    assert len(fresh) == 5000
    assert fresh == data_lines(SAMPLE / TRUTH['ascii_file'], len(fresh))
    assert json.loads((out / 'truth.json').read_text())['gain'] == TRUTH['gain']
