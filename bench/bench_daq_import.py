"""Benchmark of the DAQ import (afv_data.daq.import_recording): throughput and bounded memory.

Generates, in a temp dir, two seeded ASCII accelerometer files in the paper's format
(``#`` header lines, then ``time_s acceleration_m_s2`` at 100 kHz, ``%.5f %.6e``, as
``scripts/make_synthetic_daq.py`` writes): a small one (10 MB) and a large one (``--mb``,
default 100 MB). Each measurement runs in a fresh subprocess (this script with ``--child``)
that reads its own peak RSS (``VmHWM`` of /proc/self/status, else ``ru_maxrss``), so the
peak belongs to that one run. Every child loads the same modules first (numpy, scipy,
pyarrow.csv, tqdm, afv_data.daq and the rosbags ROS 2 Jazzy type store), so the
interpreter + library floor is the same in all of them; what loading them costs once per
``afv-ride daq import`` is measured on its own ("start-up") and is not in the MB/s.

Measured in the same run (min time and max peak RSS over ``--repeats`` fresh children):
* import of the small and the large file (``--time-column``, progress bar off, 1 kHz bag);
* ``numpy.loadtxt`` of the large file (the issue's baseline: the whole file in memory);
* pyarrow alone: ``pyarrow.csv.open_csv`` streaming the large file (column types given,
  1 MiB blocks, header lines skipped, its default threads), every batch turned into numpy
  arrays: the C parser with no checks;
* where the time of the import goes: pass 1 alone (``ascii_file.scan_file``: read, parse,
  check, keep the values; no bag), conditioning alone (the same number of values through
  ``condition_blocks``, in memory), the rest (writing the bag, bookkeeping) by difference;
* "in-memory": loadtxt + the same conditioning in one piece, what an unstreamed import holds.

The command as a user runs it (issue 18: start-up decides what a user sees), each a fresh
process, wall and CPU (user + system, ``resource.getrusage(RUSAGE_CHILDREN)`` around it):
* ``afv-ride daq import LARGE --out BAG --time-column --no-progress`` (the console script);
* the loadtxt process: ``python -c "import numpy; numpy.loadtxt(LARGE, comments='#')"``;
* start-up: ``afv-ride daq import --help`` (the interpreter, the CLI's parsers).
Target: the whole command, start-up included, no slower (wall) than loadtxt's process on a
60 MB file (``--mb 60``). ``--only-command`` runs these rows alone.

Prints throughput import / loadtxt and import / pyarrow, the CPU seconds of each row (all
threads: the import parses and conditions in two threads, so an idle second core shows in
its wall time, a busy machine does not), PASS/MISS (information only) for
"import >= loadtxt in MB/s" (issue 11) and for "peak RSS grows < 1.5x when the file grows
10x" (bounded memory), and the peak RSS ratios. MB = 10^6 bytes. Files are read from the
page cache (they were just written); the 2 cores are shared, so timings are noisy: repeat.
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

MB = 1e6
RATE_HZ = 100_000
BLOCK_LINES = 250_000
SMALL_MB = 10.0
HEADER_LINES = 6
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
    assert len(header) == HEADER_LINES
    fmt = '%.5f %.6e\n'.__mod__
    lines = 0
    with path.open('w', encoding='ascii') as f:
        written = f.write('\n'.join(header) + '\n')
        while written < size_bytes:
            k = np.arange(lines, lines + BLOCK_LINES)
            t = k / RATE_HZ
            a = (0.8 * np.sin(2 * np.pi * 2.8 * t) + 0.3 * np.sin(2 * np.pi * 11.0 * t)
                 + 0.05 * np.sin(2 * np.pi * 50.0 * t) + 0.02 * rng.standard_normal(len(k)))
            rows = list(map(fmt, zip(t.tolist(), a.tolist(), strict=True)))
            sizes = np.fromiter(map(len, rows), dtype=np.int64, count=len(rows))
            ends = written + np.cumsum(sizes)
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


def _load_modules() -> None:
    """What every child loads before it is timed (the floor)."""
    import afv_data.daq  # noqa: F401
    import pyarrow.csv  # noqa: F401
    import scipy.signal  # noqa: F401
    import tqdm  # noqa: F401
    from afv_data.bags.writer import jazzy_typestore
    jazzy_typestore()


def child(kind: str, path: str, bag: str) -> None:
    t0 = time.perf_counter()
    _load_modules()
    out: dict = {'kind': kind, 'startup_s': time.perf_counter() - t0}
    from afv_data.daq import ImportOptions, import_recording
    t0, cpu0 = time.perf_counter(), time.process_time()
    if kind == 'import':
        report = import_recording(path, bag, ImportOptions(
            time_column=True, progress=False, recording_start_ns=1_704_067_200_000_000_000))
        out.update(samples=report.sample_count, published=report.published_count,
                   rate=report.sample_rate_hz)
    elif kind == 'scan':
        from afv_data.daq import ascii_file
        with tempfile.TemporaryFile(dir=os.path.dirname(bag)) as spill:
            scan = ascii_file.scan_file(path, time_column=True, value_limit=None,
                                        on_values=lambda x: spill.write(np.ascontiguousarray(x)))
        out.update(samples=scan.sample_count)
    elif kind == 'condition':
        from afv_data.daq import ImportOptions
        from afv_data.daq.conditioning import Conditioning, condition_blocks
        n, step = int(bag), ImportOptions().block_samples
        x = np.random.default_rng(5).standard_normal(n)      # made before the clock starts
        c = Conditioning(RATE_HZ, 100.0, 4, 1000.0, 0.0)
        from afv_data.daq.importer import CONDITION_WORKERS
        t0, cpu0 = time.perf_counter(), time.process_time()
        out.update(published=sum(len(b) for b in condition_blocks(
            (x[i:i + step] for i in range(0, n, step)), c, step=step,
            workers=CONDITION_WORKERS)), samples=n)
    elif kind == 'loadtxt':
        data = np.loadtxt(path, comments='#')
        out.update(samples=int(data.shape[0]))
    elif kind == 'pyarrow':
        import pyarrow as pa
        from pyarrow import csv
        names = ['time_s', 'acceleration']
        reader = csv.open_csv(
            path, read_options=csv.ReadOptions(skip_rows=HEADER_LINES, column_names=names,
                                               block_size=1 << 20),
            parse_options=csv.ParseOptions(delimiter=' '),
            convert_options=csv.ConvertOptions(column_types={n: pa.float64() for n in names}))
        n = 0
        for batch in reader:
            batch.column(0).to_numpy()
            n += len(batch.column(1).to_numpy())
        out.update(samples=n)
    elif kind == 'inmemory':
        from afv_data.daq.conditioning import Conditioning, condition
        data = np.loadtxt(path, comments='#')
        x = data[:, 1]
        rate = (len(x) - 1) / (data[-1, 0] - data[0, 0])
        y = condition(x, Conditioning(rate, 100.0, 4, 1000.0, float(x.mean())))
        out.update(samples=int(data.shape[0]), published=len(y))
    elif kind != 'floor':
        raise SystemExit(f'unknown child kind {kind!r}')
    out['seconds'] = time.perf_counter() - t0
    out['cpu_s'] = time.process_time() - cpu0         # all threads
    out['peak_rss'] = _peak_rss_bytes()
    print(json.dumps(out))


def run_child(kind: str, path: Path | None = None, bag: Path | str | None = None) -> dict:
    cmd = [sys.executable, os.path.abspath(__file__), '--child', kind, str(path or ''),
           str(bag or '')]
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise SystemExit(f'child {kind} failed ({done.returncode}):\n{done.stderr}')
    result = json.loads(done.stdout.strip().splitlines()[-1])
    if isinstance(bag, Path) and bag.is_dir():
        result['bag_bytes'] = sum(p.stat().st_size for p in bag.rglob('*') if p.is_file())
        shutil.rmtree(bag)
    return result


def process_cost(cmd: list[str], cwd: Path) -> tuple[float, float]:
    """Wall and CPU seconds (user + system) of one fresh process ``cmd`` to its end."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, check=False, cwd=cwd)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f'{" ".join(cmd)} failed ({done.returncode}):\n{done.stderr}')
    return wall, after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime


def command_rows(path: Path, tmp: Path, repeats: int) -> None:
    """``afv-ride daq import`` as a user runs it vs loadtxt's process, start-up apart."""
    exe = str(Path(sys.executable).parent / 'afv-ride')
    bag = tmp / 'bag_command'
    rows = {
        'afv-ride daq import': [exe, 'daq', 'import', str(path), '--out', str(bag),
                                '--time-column', '--no-progress'],
        'loadtxt process': [sys.executable, '-c',
                            f'import numpy; numpy.loadtxt({str(path)!r}, comments="#")'],
        'start-up (--help)': [exe, 'daq', 'import', '--help'],
    }
    best = {label: [float('inf'), float('inf')] for label in rows}
    for _ in range(max(1, repeats)):               # interleaved: load changes over time
        for label, cmd in rows.items():
            shutil.rmtree(bag, ignore_errors=True)
            wall, cpu = process_cost(cmd, tmp)
            best[label] = [min(best[label][0], wall), min(best[label][1], cpu)]
    shutil.rmtree(bag, ignore_errors=True)
    size = path.stat().st_size / MB
    print(f'the command as a user runs it, {size:.1f} MB, fresh processes, min of {repeats}:')
    print(f'{"process":<20} {"wall s":>7} {"cpu s":>6}')
    for label, (wall, cpu) in best.items():
        print(f'{label:<20} {wall:>7.2f} {cpu:>6.2f}')
    (cmd_wall, cmd_cpu), (txt_wall, txt_cpu) = best['afv-ride daq import'], best['loadtxt process']
    start_wall, start_cpu = best['start-up (--help)']
    print(f'command / loadtxt process: wall {cmd_wall / txt_wall:.2f}, CPU '
          f'{cmd_cpu / txt_cpu:.2f}; start-up {start_wall:.2f} s wall, {start_cpu:.2f} s CPU '
          f'({start_wall / cmd_wall:.0%} of the command\'s wall)')
    verdict = 'PASS' if cmd_wall <= txt_wall else 'MISS'
    print(f'{verdict}: afv-ride daq import, start-up included, {cmd_wall / txt_wall:.2f}x the '
          f'wall time of the loadtxt process (target <= 1 on 60 MB) (information only)')


def startup_s(tmp: Path) -> float:
    """What loading the modules costs a fresh ``afv-ride daq import`` (python -c, min of 3)."""
    code = ('import time; t0 = time.perf_counter(); import sys; '
            f'sys.path.insert(0, {os.path.dirname(os.path.abspath(__file__))!r}); '
            'import bench_daq_import as b; b._load_modules(); print(time.perf_counter() - t0)')
    times = []
    for _ in range(3):
        done = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                              check=True, cwd=tmp)
        times.append(float(done.stdout.strip().splitlines()[-1]))
    return min(times)


# ---------------------------------------------------------------- main

def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--mb', type=float, default=100.0, help='large file size, MB (default 100)')
    parser.add_argument('--small-mb', type=float, default=SMALL_MB, help='small file size, MB (10)')
    parser.add_argument('--repeats', type=int, default=3, help='fresh children per measurement (3)')
    parser.add_argument('--keep', action='store_true', help='keep the temp dir (files)')
    parser.add_argument('--only-command', action='store_true',
                        help='only the command vs the loadtxt process (large file)')
    parser.add_argument('--child', nargs=3, metavar=('KIND', 'PATH', 'BAG'), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        child(*args.child)
        return

    tmp = Path(tempfile.mkdtemp(prefix='bench_daq_import_'))
    try:
        t0 = time.perf_counter()
        files = {}
        sizes = (('small', args.small_mb, 1),) * (not args.only_command) + (('large', args.mb, 2),)
        for name, mb, seed in sizes:
            path = tmp / f'seat_accel_100kHz_{name}.txt'
            lines = write_recording(path, int(mb * MB), seed)
            files[name] = (path, path.stat().st_size, lines)
        print(f'generated {" + ".join(f"{f[1] / MB:.1f} MB" for f in files.values())} in '
              f'{time.perf_counter() - t0:.1f} s ({tmp}); {args.repeats} fresh child(ren) per row, '
              'min time, max peak RSS; rows interleaved')

        large, large_size, large_lines = files['large']
        command_rows(large, tmp, args.repeats)
        if args.only_command:
            return
        rows: dict[str, tuple[int, list[dict]]] = {}
        plan = [('import small', 'import', files['small'][0], tmp / 'bag_small'),
                ('import large', 'import', large, tmp / 'bag_large'),
                ('loadtxt large', 'loadtxt', large, None),
                ('pyarrow large', 'pyarrow', large, None),
                ('pass 1 large', 'scan', large, tmp / 'spill'),
                ('condition', 'condition', None, str(large_lines)),
                ('in-memory', 'inmemory', large, None)]
        floor_runs = []
        for _ in range(max(1, args.repeats)):          # interleaved: load changes over time
            floor_runs.append(run_child('floor'))
            for label, kind, path, bag in plan:
                size = files['small'][1] if label == 'import small' else large_size
                rows.setdefault(label, (size, []))[1].append(run_child(kind, path, bag))
        floor = max(r['peak_rss'] for r in floor_runs)
        result = {}
        for label, (size, runs) in rows.items():
            r = dict(runs[0])
            r['seconds'] = min(x['seconds'] for x in runs)
            r['cpu_s'] = min(x['cpu_s'] for x in runs)
            r['peak_rss'] = max(x['peak_rss'] for x in runs)
            result[label] = (size, r)
        for name in ('small', 'large'):
            got = result[f'import {name}'][1]['samples']
            if got != files[name][2]:
                raise SystemExit(f'{files[name][0]}: imported {got} samples, wrote '
                                 f'{files[name][2]}')

        print(f'{"run":<14} {"file MB":>8} {"rows":>9} {"wall s":>7} {"MB/s":>7} {"cpu s":>6} '
              f'{"peak RSS MB":>11} {"above floor":>11}')
        print(f'{"floor":<14} {"-":>8} {"-":>9} {"-":>7} {"-":>7} {"-":>6} {floor / MB:>11.1f} '
              f'{0.0:>11.1f}   (python + numpy, scipy, pyarrow, afv_data.daq, type store)')
        for label, (size, r) in result.items():
            mbs = f'{size / MB / r["seconds"]:>7.1f}' if label != 'condition' else '      -'
            print(f'{label:<14} {size / MB:>8.1f} {r["samples"]:>9} {r["seconds"]:>7.2f} {mbs} '
                  f'{r["cpu_s"]:>6.2f} {r["peak_rss"] / MB:>11.1f} '
                  f'{(r["peak_rss"] - floor) / MB:>11.1f}')

        small_i, large_i = result['import small'][1], result['import large'][1]
        loadtxt, arrow = result['loadtxt large'][1], result['pyarrow large'][1]
        scan, cond = result['pass 1 large'][1], result['condition'][1]
        inmemory = result['in-memory'][1]
        growth = files['large'][1] / files['small'][1]
        mbs = large_size / MB / large_i['seconds']
        speed = loadtxt['seconds'] / large_i['seconds']
        print(f'throughput import / numpy.loadtxt: {mbs:.1f} / '
              f'{large_size / MB / loadtxt["seconds"]:.1f} MB/s = {speed:.2f}; '
              f'import / pyarrow alone: {mbs:.1f} / '
              f'{large_size / MB / arrow["seconds"]:.1f} MB/s = '
              f'{arrow["seconds"] / large_i["seconds"]:.2f}')
        rest = large_i['seconds'] - scan['seconds'] - cond['seconds']
        print(f'where the import time goes ({large_i["seconds"]:.2f} s): pass 1 (read, parse, '
              f'check, keep the values) {scan["seconds"]:.2f} s, conditioning '
              f'{cond["seconds"]:.2f} s, '
              f'the rest (read back, write {large_i["published"]} messages, bag) {rest:.2f} s')
        print(f'start-up of a fresh import (module loading, type store; not in MB/s): '
              f'{startup_s(tmp):.2f} s')
        rss_ratio = large_i['peak_rss'] / small_i['peak_rss']
        above = ((large_i['peak_rss'] - floor) / (small_i['peak_rss'] - floor)
                 if small_i['peak_rss'] > floor else float('nan'))
        print(f'peak RSS import large / small: {large_i["peak_rss"] / MB:.1f} / '
              f'{small_i["peak_rss"] / MB:.1f} MB = {rss_ratio:.2f} (above the floor: '
              f'{above:.2f}) while the file grows {growth:.1f}x')
        above_loadtxt = (large_i['peak_rss'] - floor) / max(1, loadtxt['peak_rss'] - floor)
        print(f'peak RSS import large / loadtxt large: '
              f'{large_i["peak_rss"] / loadtxt["peak_rss"]:.2f} (above the floor: '
              f'{above_loadtxt:.2f}); loadtxt holds the whole file: '
              f'{(loadtxt["peak_rss"] - floor) / large_size:.2f} B of RSS per file byte')
        print(f'peak RSS import large / in-memory large: '
              f'{large_i["peak_rss"] / inmemory["peak_rss"]:.2f} (above the floor: '
              f'{(large_i["peak_rss"] - floor) / max(1, inmemory["peak_rss"] - floor):.2f})')
        print(f'import large: {large_i["published"]} Imu messages at {1000:g} Hz, bag '
              f'{large_i.get("bag_bytes", 0) / MB:.1f} MB; temporary file '
              f'{8 * large_lines / MB:.1f} MB (8 B per sample); '
              f'{large_i["seconds"] / (large_lines / RATE_HZ):.4f} s per '
              'recorded second')
        print(f'CPU seconds (all threads) import / loadtxt: {large_i["cpu_s"]:.2f} / '
              f'{loadtxt["cpu_s"]:.2f} = {large_i["cpu_s"] / loadtxt["cpu_s"]:.2f}; the import '
              'parses and conditions in 2 threads each, so its wall time gains only from an '
              'idle second core')
        verdict = 'PASS' if speed >= 1.0 else 'MISS'
        print(f'{verdict}: import throughput {speed:.2f}x numpy.loadtxt (target >= 1) '
              '(information only)')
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
