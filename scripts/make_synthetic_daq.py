#!/usr/bin/env python3
"""Make the SYNTHETIC sample DAQ recording of the paper's test track (ERRATA 12).

The paper's measured seat acceleration (section 3.2, Fig. 8b) was never published, so this
script makes a stand-in with a KNOWN truth, for testing ``afv-ride compare``. The output is
SYNTHETIC: it is the model's own output seen through a made-up sensor, not a measurement.

1. Simulates ``seat.acceleration`` of the 14-dof model (preset ``plausible``) on the paper's
   track (two (1 - cos) waves, A' = 0.15 m, lambda = 4 m, every wheel over the same ground)
   at 40 km/h, at 100 kHz, from rest, delayed by a known ``--delay``.
2. Applies a piezo accelerometer model: Butterworth high-pass (order ``--highpass-order``,
   ``--highpass-hz``; scipy.signal.butter, causal, from rest), a gain error ``--gain``,
   white noise (``--noise-rms`` at 100 kHz, seeded) and 50 Hz mains hum.
3. Writes it in the ASCII recording format (``#`` header lines carrying the metadata and
   the word SYNTHETIC, then ``time_s acceleration_m_s2`` rows at 100 kHz, ``--duration`` s).
4. Imports it with ``afv_data.daq.import_recording`` (zero-phase 100 Hz low-pass, 1 kHz) into
   ``<out>/bag`` (``/daq/seat/imu``), and writes ``truth.json`` and ``README.md``.

Reproducible: the same arguments (and seed) give the same files. Run from the repository:
``.venv/bin/python scripts/make_synthetic_daq.py [--force]``.
"""
from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

import numpy as np
from scipy import signal

REPO = Path(__file__).resolve().parents[1]
DEFAULT_OUT = REPO / 'bags' / 'synthetic_paper_track'
ASCII_NAME = 'synthetic_seat_accel_100kHz.txt'
BAG_NAME = 'bag'
RECORDING_START_NS = 1_704_067_200_000_000_000   # 2024-01-01T00:00:00Z, fixed for reproducibility


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--out', type=Path, default=DEFAULT_OUT, help='output directory')
    parser.add_argument('--preset', default='plausible')
    parser.add_argument('--speed-kmh', type=float, default=40.0)
    parser.add_argument('--sample-rate', type=float, default=100_000.0, help='Hz')
    parser.add_argument('--duration', type=float, default=3.0, help='record length, s')
    parser.add_argument('--gain', type=float, default=1.08, help='sensor gain error (x)')
    parser.add_argument('--delay', type=float, default=0.025, help='sensor/DAQ delay, s')
    parser.add_argument('--highpass-hz', type=float, default=0.5)
    parser.add_argument('--highpass-order', type=int, default=1)
    parser.add_argument('--noise-rms', type=float, default=0.02, help='white noise, m/s^2 r.m.s.')
    parser.add_argument('--hum-amplitude', type=float, default=0.05, help='50 Hz hum, m/s^2 peak')
    parser.add_argument('--hum-hz', type=float, default=50.0)
    parser.add_argument('--publish-rate', type=float, default=1000.0, help='bag rate, Hz')
    parser.add_argument('--seed', type=int, default=2631)
    parser.add_argument('--force', action='store_true', help='replace an existing output')
    return parser.parse_args(argv)


def true_seat_acceleration(preset: str, speed_kmh: float, time: np.ndarray) -> np.ndarray:
    """Model seat acceleration (m/s^2) at ``time`` (uniform; the vehicle is at rest before 0)."""
    from afv_dynamics.model import build_model, load_preset, simulate
    from afv_terrain.profiles import make_profile
    from afv_terrain.wheels import WheelSampler, speed_from_kmh

    params = load_preset(preset)
    sampler = WheelSampler(make_profile('paper-track'), params.vehicle.wheel_positions,
                           speed_from_kmh(speed_kmh))
    inputs = sampler.sample(time)
    return simulate(build_model(params), time, inputs.displacement,
                    inputs.velocity).output('seat.acceleration')


def sensor_output(true_accel: np.ndarray, time: np.ndarray, args) -> np.ndarray:
    """High-pass (causal, from rest), gain, white noise and mains hum."""
    rng = np.random.default_rng(args.seed)
    hum_phase = rng.uniform(0.0, 2.0 * np.pi)   # drawn first: a shorter record is a prefix
    sos = signal.butter(args.highpass_order, args.highpass_hz, btype='highpass', output='sos',
                        fs=args.sample_rate)
    measured = args.gain * signal.sosfilt(sos, true_accel)
    measured += args.noise_rms * rng.standard_normal(time.size)
    measured += args.hum_amplitude * np.sin(2.0 * np.pi * args.hum_hz * time + hum_phase)
    return measured


def header_lines(args) -> list[str]:
    return [
        'SYNTHETIC seat acceleration recording -- NOT a measurement',
        'made by scripts/make_synthetic_daq.py (AFV Ride); truth in truth.json',
        f'vehicle: 14-dof model, preset {args.preset}, output seat.acceleration',
        f"track: paper-track, A' 0.15 m, lambda 4 m, 2 waves, speed {args.speed_kmh:g} km/h",
        f'sensor: piezo model, high-pass order {args.highpass_order} at {args.highpass_hz:g} Hz, '
        f'gain {args.gain:g}, delay {args.delay * 1e3:g} ms, noise {args.noise_rms:g} m/s^2 rms, '
        f'hum {args.hum_amplitude:g} m/s^2 at {args.hum_hz:g} Hz, seed {args.seed}',
        f'sample_rate_hz: {args.sample_rate:g}',
        f'record_length_s: {args.duration:g}',
        'units: m/s^2',
        'columns: time_s acceleration_m_s2',
    ]


def write_ascii(path: Path, time: np.ndarray, accel: np.ndarray, args) -> None:
    header = '\n'.join(header_lines(args))
    np.savetxt(path, np.column_stack([time, accel]), fmt=['%.5f', '%.6e'], header=header,
               comments='# ')


def truth(args, ascii_path: Path, report) -> dict:
    return {
        'synthetic': True,
        'note': 'SYNTHETIC recording: model output through a made-up sensor, not a measurement',
        'generator': 'scripts/make_synthetic_daq.py',
        'preset': args.preset, 'output': 'seat.acceleration', 'profile': 'paper-track',
        'amplitude_m': 0.15, 'wavelength_m': 4.0, 'cycles': 2, 'speed_kmh': args.speed_kmh,
        'gain': args.gain, 'delay_s': args.delay,
        'highpass_hz': args.highpass_hz, 'highpass_order': args.highpass_order,
        'highpass': 'scipy.signal.butter highpass, sos, causal sosfilt from rest',
        'noise_rms_m_s2': args.noise_rms, 'hum_amplitude_m_s2': args.hum_amplitude,
        'hum_hz': args.hum_hz, 'seed': args.seed,
        'sample_rate_hz': args.sample_rate, 'record_length_s': args.duration,
        'time_zero': 'the front wheel reaches the start of the first wave at t = 0 of the file '
                     '(before the delay)',
        'ascii_file': ascii_path.name, 'bag': BAG_NAME, 'topic': report.topic,
        'bag_rate_hz': report.publish_rate_hz, 'recording_start_ns': report.recording_start_ns,
        'import': 'afv_data.daq.import_recording: offset removal, zero-phase Butterworth '
                  'low-pass order 4 at 100 Hz, resample_poly to the bag rate',
    }


def readme(info: dict, ascii_size: int) -> str:
    return f"""# SYNTHETIC sample recording: paper track, 40 km/h

**SYNTHETIC.** Nothing here was measured. The paper's recorded seat acceleration was never
published (ERRATA 12), so this is the model's own seat acceleration seen through a made-up
piezo sensor with a known truth, for testing `afv-ride compare`. Do not cite it as data.

Made by `scripts/make_synthetic_daq.py` (seeded, reproducible):

| file | what |
|---|---|
| `{info['ascii_file']}` | ASCII, `#` header lines (metadata, the word SYNTHETIC), then `time_s acceleration_m_s2` at {info['sample_rate_hz']:g} Hz, {info['record_length_s']:g} s ({ascii_size / 1e6:.1f} MB) |
| `bag/` | the file imported with `afv_data.daq` (zero-phase 100 Hz low-pass, {info['bag_rate_hz']:g} Hz), `sensor_msgs/Imu` on `{info['topic']}`, stamps from 2024-01-01T00:00:00Z |
| `truth.json` | the truth below, machine-readable |

Truth:
* signal: `seat.acceleration` of the 14-dof model, preset `{info['preset']}`, from rest, on the
  paper track (two (1 - cos) waves, A' = 0.15 m, lambda = 4 m) at {info['speed_kmh']:g} km/h;
  t = 0 of the file is when the front wheel reaches the first wave (before the delay);
* sensor: Butterworth high-pass order {info['highpass_order']} at {info['highpass_hz']:g} Hz (causal, from rest),
  **gain {info['gain']:g}**, **delay {info['delay_s'] * 1e3:g} ms**, white noise {info['noise_rms_m_s2']:g} m/s^2 r.m.s.
  (at {info['sample_rate_hz']:g} Hz), {info['hum_hz']:g} Hz hum {info['hum_amplitude_m_s2']:g} m/s^2 peak, seed {info['seed']}.

With SIM a bag or CSV of the same simulation (seat acceleration, same track and speed),

    afv-ride compare bags/synthetic_paper_track/bag SIM --highpass-b-hz {info['highpass_hz']:g} --highpass-order {info['highpass_order']}

should report `lag_s` near {info['delay_s']:g} and `weighted_rms_ratio` near {info['gain']:g}
(tests/test_synthetic_daq.py checks this). Without `--highpass-b` the sensor's high-pass
phase lead, about atan(f_c/f) / (2 pi f) (some 10 ms at the track's 2.8 Hz), is folded into
the lag and the Wk ratio drops too. A shorter record (`--duration`) is a prefix of a longer
one with the same seed. Regenerate with `.venv/bin/python scripts/make_synthetic_daq.py --force`.
"""


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    from afv_data.daq import ImportOptions, import_recording

    out: Path = args.out
    if out.exists():
        if not args.force:
            print(f'{out} exists; use --force to replace it', file=sys.stderr)
            return 2
        shutil.rmtree(out)
    out.mkdir(parents=True)
    count = int(round(args.duration * args.sample_rate))
    time = np.arange(count) / args.sample_rate
    accel = sensor_output(true_seat_acceleration(args.preset, args.speed_kmh, time - args.delay),
                          time, args)
    ascii_path = out / ASCII_NAME
    write_ascii(ascii_path, time, accel, args)
    report = import_recording(ascii_path, out / BAG_NAME, ImportOptions(
        time_column=True, units='m/s2', sensor='SYNTHETIC piezo accelerometer model',
        recording_start_ns=RECORDING_START_NS, publish_rate_hz=args.publish_rate,
        progress=False))
    info = truth(args, ascii_path, report)
    (out / 'truth.json').write_text(json.dumps(info, indent=2) + '\n', 'utf8')
    (out / 'README.md').write_text(readme(info, ascii_path.stat().st_size), 'utf8')
    print(f'wrote {ascii_path} ({ascii_path.stat().st_size / 1e6:.1f} MB), {out / BAG_NAME} '
          f'({report.published_count} messages), truth.json, README.md')
    return 0


if __name__ == '__main__':
    sys.exit(main())
