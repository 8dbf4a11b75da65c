"""Benchmark of the streamed DAQ import (afv_ride.daq.import_recording), issue: bounded memory.

Generates, in a temp dir, two seeded ASCII accelerometer files in the paper's format
(``#`` header lines, then ``time_s acceleration_m_s2`` at 100 kHz, ``%.5f %.6e``, as
``scripts/make_synthetic_daq.py`` writes): a small one (10 MB) and a large one (``--mb``,
default 100 MB). Each measurement runs in a fresh subprocess (this script with ``--child``)
that reads its own peak RSS (``VmHWM`` of /proc/self/status, else ``ru_maxrss``), so the
peak belongs to that one run. Every child imports the same modules first (numpy, scipy,
afv_ride.daq, tqdm), so the interpreter + library floor is the same in all of them.

Measured in the same run:
* import of the small and the large file (progress bar off): wall time, MB/s, peak RSS;
* floor: a child that only imports the modules;
* baseline memory: ``numpy.loadtxt`` of the large file (the whole file in memory, the
  in-memory way of reading it), and "in-memory": loadtxt + the same conditioning in one
  piece (``afv_ride.daq.conditioning.condition``: offset, zero-phase 100 Hz low-pass,
  resample to 1 kHz), i.e. what an unstreamed import holds before writing;
* baseline speed: reading the large file line by line in Python (``for line in f``).

Prints ratios: peak RSS large / small import (bounded memory: ~1 while the file grows
10x), import vs loadtxt peak RSS, import throughput vs line-by-line reading, and PASS/MISS
(information only) for "peak RSS grows < 1.5x when the file grows 10x".
MB = 10^6 bytes throughout. Files are read from the page cache (they were just written).
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from afv_ride.daq.importer import ImportOptions

MB = 1e6
RATE_HZ = 100_000
BLOCK_LINES = 250_000
SMALL_MB = 10.0
TARGET_GROWTH = 1.5      # peak RSS may grow < 1.5x while the file grows 10x


# ---------------------------------------------------------------- file generation

def write_recording(path: Path, size_bytes: int, seed: int) -> int:
    """Write a ``size_bytes`` ASCII recording (header + time, acceleration); returns lines."""
    rng = np.random.default_rng(seed)
    header = [
        '# SYNTHETIC seat acceleration recording -- NOT a measurement',
        f'# made by bench/bench_daq_import.py (AFV Ride), seed {seed}',
        '# signal: 0.8 sin(2 pi 2.8 t) + 0.3 sin(2 pi 11 t) + 0.05 sin(2 pi 50 t) + 0.02 noise',
        f'# sample_rate_hz: {RATE_HZ}',
        '# units: m/s^2',
        '# columns: time_s acceleration_m_s2',
    ]
    fmt = '%.5f %.6e\n'.__mod__
    lines = 0
    with path.open('w', encoding='ascii') as f:
        written = f.write('\n'.join(header) + '\n')
        while written < size_bytes:
            k = np.arange(lines, lines + BLOCK_LINES)
            t = k / RATE_HZ
            a = (0.8 * np.sin(2 * np.pi * 2.8 * t) + 0.3 * np.sin(2 * np.pi * 11.0 * t)
                 + 0.05 * np.sin(2 * np.pi * 50.0 * t) + 0.02 * rng.standard_normal(len(k)))
            rows = list(map(fmt, zip(t.tolist(), a.tolist())))
            ends = written + np.cumsum(np.fromiter(map(len, rows), dtype=np.int64, count=len(rows)))
            keep = int(np.searchsorted(ends, size_bytes)) + 1   # the line that reaches the size
            rows = rows[:keep]
            written += f.write(''.join(rows))
            lines += len(rows)
    return lines


# ---------------------------------------------------------------- children

def _peak_rss_bytes() -> int:
    try:
        with open('/proc/self/status', encoding='ascii') as f:
            for line in f:
                if line.startswith('VmHWM:'):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024   # kB on Linux


def child(kind: str, path: str, bag: str) -> None:
    import scipy.signal  # noqa: F401  (same floor in every child)
    import tqdm  # noqa: F401

    from afv_ride.daq import ImportOptions, import_recording
    out: dict = {'kind': kind}
    t0 = time.perf_counter()
    if kind == 'import':
        report = import_recording(path, bag, ImportOptions(
            time_column=True, progress=False, recording_start_ns=1_704_067_200_000_000_000))
        out.update(samples=report.sample_count, published=report.published_count,
                   rate=report.sample_rate_hz)
    elif kind == 'loadtxt':
        data = np.loadtxt(path, comments='#')
        out.update(samples=int(data.shape[0]))
    elif kind == 'inmemory':
        from afv_ride.daq.conditioning import Conditioning, condition
        data = np.loadtxt(path, comments='#')
        x = data[:, 1]
        rate = (len(x) - 1) / (data[-1, 0] - data[0, 0])
        y = condition(x, Conditioning(rate, 100.0, 4, 1000.0, float(x.mean())))
        out.update(samples=int(data.shape[0]), published=len(y))
    elif kind == 'lines':
        n = 0
        with open(path, encoding='utf-8') as f:
            for _ in f:
                n += 1
        out.update(samples=n)
    elif kind != 'floor':
        raise SystemExit(f'unknown child kind {kind!r}')
    out['seconds'] = time.perf_counter() - t0
    out['peak_rss'] = _peak_rss_bytes()
    print(json.dumps(out))


def run_child(kind: str, path: Path | None = None, bag: Path | None = None) -> dict:
    cmd = [sys.executable, os.path.abspath(__file__), '--child', kind, str(path or ''),
           str(bag or '')]
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise SystemExit(f'child {kind} failed ({done.returncode}):\n{done.stderr}')
    result = json.loads(done.stdout.strip().splitlines()[-1])
    if bag is not None and bag.exists():
        result['bag_bytes'] = sum(p.stat().st_size for p in bag.rglob('*') if p.is_file())
        shutil.rmtree(bag)
    return result


def best(kind: str, repeats: int, path: Path | None = None, bag: Path | None = None) -> dict:
    """min time and max peak RSS over ``repeats`` fresh children."""
    runs = [run_child(kind, path, bag) for _ in range(max(1, repeats))]
    out = dict(runs[0])
    out['seconds'] = min(r['seconds'] for r in runs)
    out['peak_rss'] = max(r['peak_rss'] for r in runs)
    out['peak_rss_min'] = min(r['peak_rss'] for r in runs)
    return out


# ---------------------------------------------------------------- main

def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--mb', type=float, default=100.0, help='large file size, MB (default 100)')
    parser.add_argument('--small-mb', type=float, default=SMALL_MB, help='small file size, MB (10)')
    parser.add_argument('--repeats', type=int, default=2, help='fresh children per measurement (2)')
    parser.add_argument('--keep', action='store_true', help='keep the temp dir (files)')
    parser.add_argument('--child', nargs=3, metavar=('KIND', 'PATH', 'BAG'), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        child(*args.child)
        return

    tmp = Path(tempfile.mkdtemp(prefix='bench_daq_import_'))
    try:
        t0 = time.perf_counter()
        files = {}
        for name, mb, seed in (('small', args.small_mb, 1), ('large', args.mb, 2)):
            path = tmp / f'seat_accel_100kHz_{name}.txt'
            lines = write_recording(path, int(mb * MB), seed)
            files[name] = (path, path.stat().st_size, lines)
        print(f'generated {files["small"][1] / MB:.1f} MB + {files["large"][1] / MB:.1f} MB in '
              f'{time.perf_counter() - t0:.1f} s ({tmp}); {args.repeats} fresh child(ren) per row, '
              'min time, max peak RSS')

        floor = best('floor', args.repeats)
        rows = {}
        for name in ('small', 'large'):
            path, size, lines = files[name]
            r = best('import', args.repeats, path, tmp / f'bag_{name}')
            if r['samples'] != lines:
                raise SystemExit(f'{path}: imported {r["samples"]} samples, wrote {lines}')
            rows[f'import {name}'] = (size, r)
        large, large_size, large_lines = files['large']
        rows['loadtxt large'] = (large_size, best('loadtxt', args.repeats, large))
        rows['in-memory large'] = (large_size, best('inmemory', args.repeats, large))
        rows['lines large'] = (large_size, best('lines', args.repeats, large))

        print(f'{"run":<14} {"file MB":>8} {"rows":>9} {"wall s":>7} {"MB/s":>7} '
              f'{"peak RSS MB":>11} {"above floor":>11}')
        print(f'{"floor":<14} {"-":>8} {"-":>9} {"-":>7} {"-":>7} {floor["peak_rss"] / MB:>11.1f} '
              f'{0.0:>11.1f}   (python + numpy, scipy, afv_ride.daq, tqdm imported)')
        for label, (size, r) in rows.items():
            print(f'{label:<14} {size / MB:>8.1f} {r["samples"]:>9} {r["seconds"]:>7.2f} '
                  f'{size / MB / r["seconds"]:>7.1f} {r["peak_rss"] / MB:>11.1f} '
                  f'{(r["peak_rss"] - floor["peak_rss"]) / MB:>11.1f}')

        small_i, large_i = rows['import small'][1], rows['import large'][1]
        loadtxt, lines = rows['loadtxt large'][1], rows['lines large'][1]
        inmemory = rows['in-memory large'][1]
        growth = files['large'][1] / files['small'][1]
        f0 = floor['peak_rss']
        rss_ratio = large_i['peak_rss'] / small_i['peak_rss']
        above = ((large_i['peak_rss'] - f0) / (small_i['peak_rss'] - f0)
                 if small_i['peak_rss'] > f0 else float('nan'))
        print(f'peak RSS import large / small: {rss_ratio:.2f} (above the floor: {above:.2f}) '
              f'while the file grows {growth:.1f}x')
        print(f'peak RSS import large / loadtxt large: {large_i["peak_rss"] / loadtxt["peak_rss"]:.2f}'
              f' (above the floor: {(large_i["peak_rss"] - f0) / max(1, loadtxt["peak_rss"] - f0):.2f})'
              f'; loadtxt holds the whole file: {(loadtxt["peak_rss"] - f0) / large_size:.2f} B of '
              'RSS per file byte')
        print(f'peak RSS import large / in-memory large: '
              f'{large_i["peak_rss"] / inmemory["peak_rss"]:.2f} (above the floor: '
              f'{(large_i["peak_rss"] - f0) / max(1, inmemory["peak_rss"] - f0):.2f})')
        mbs = large_size / MB / large_i['seconds']
        print(f'throughput import large / line-by-line read: {mbs:.1f} / '
              f'{large_size / MB / lines["seconds"]:.1f} MB/s = '
              f'{lines["seconds"] / large_i["seconds"]:.3f} (the import reads the file twice: '
              f'per pass {2 * lines["seconds"] / large_i["seconds"]:.3f}); '
              f'vs loadtxt {loadtxt["seconds"] / large_i["seconds"]:.3f}')
        print(f'import large: {large_i["published"]} Imu messages at {1000:g} Hz, bag '
              f'{large_i.get("bag_bytes", 0) / MB:.1f} MB; '
              f'{large_i["seconds"] / (large_lines / RATE_HZ):.3f} s per recorded second')
        step = ImportOptions().block_samples
        if files['small'][2] < step:
            print(f'note: the small file ({files["small"][2]} samples) is shorter than one '
                  f'conditioning block (ImportOptions.block_samples = {step}), so its import never '
                  'reaches the steady-state working set; the large one does')
        verdict = 'PASS' if rss_ratio < TARGET_GROWTH else 'MISS'
        print(f'{verdict}: peak RSS grows {rss_ratio:.2f}x (target < {TARGET_GROWTH}x) when the '
              f'file grows {growth:.1f}x (information only)')
    finally:
        if args.keep:
            print(f'kept {tmp}')
        else:
            shutil.rmtree(tmp, ignore_errors=True)


if __name__ == '__main__':
    main()
