#!/usr/bin/env python3
"""Benchmark of long rides (issue 11): bag size, peak memory and speed, zstd vs plain chunks.

`afv-ride ride` (ISO 8608 class D, 30 km/h, fast mode, the recorder on) as a fresh process
per ride, in the same run:

1. zstd chunks (the default) and plain chunks (``--bag-compression none``) for
   ``--duration-s`` of simulated time: bag size (MB, MB per simulated second), peak RSS of
   the process (``os.wait4``'s ``ru_maxrss``: the graph, the recorder and the end-of-run
   figures and plot read back from the bag), real-time factor of the graph, wall time of
   the whole command; ratios zstd / none.
2. memory against duration: the zstd ride again at ``--short-s``; peak RSS long / short
   (flat when nothing grows with the ride).
3. the end-of-run read-back alone, on the long zstd bag, each in a fresh process: streamed
   (``afv_data.end_of_run.summarise_ride``, what `ride` does) against the former way (both
   topics read whole with ``read_series``, then the figures of the arrays): peak RSS and
   wall time.

When ``--duration-s`` is under an hour the hour is extrapolated from it (bag size per
simulated second, RTF and peak RSS as measured: RSS only if part 2 shows it flat) and
printed as such. A 1-hour ride at the graph's ~4x real time takes ~15 min per ride here.

Run:  .venv/bin/python bench/bench_long_ride.py [--duration-s 3600] [--short-s 300] [--keep]
Loopback only (DDS on 127.0.0.1); domain ROS_DOMAIN_ID or 79.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

VENV_BIN = Path(sys.executable).parent
HOUR_S = 3600.0
ISSUE_BAG_MB_PER_S = 654.0 / 600.0     # the issue's 10-minute ride: 654 MB
ISSUE_PEAK_RSS_MB = 366.0

READ_BACK = '''
import json, resource, sys, time
mode, bag = sys.argv[1], sys.argv[2]
start = time.perf_counter()
if mode == 'streamed':
    from afv_data.end_of_run import BagCollector, plot_ride, summarise_ride
    summary = summarise_ride(BagCollector(bag), 1000.0)
    plot_ride(sys.argv[3], summary.plot_series, 'read-back bench')
    seat = summary.figures['seat']['weighted_rms_m_s2']
else:
    import numpy as np
    from afv_data.bags import read_series
    from afv_data.end_of_run import RIDE_OUTPUTS
    from afv_ride.run.figures import run_figures
    from afv_ride.run.plot import plot_run
    series = {}
    for label, topic in RIDE_OUTPUTS.items():
        stamps, values = read_series(bag, topic, 'linear_acceleration.z', stamps_ns=True)
        series[label + '.acceleration'] = values
    time_s = (stamps - stamps[0]) * 1e-9
    figures = run_figures(series, 1000.0)
    plot_run(sys.argv[3], time_s, series, 'read-back bench')
    seat = figures['seat']['weighted_rms_m_s2']
print(json.dumps({'wall_s': time.perf_counter() - start, 'seat_weighted_rms': seat,
                  'peak_rss_mb': resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
'''


def run_measured(argv: list[str], env: dict) -> tuple[str, float, float]:
    """Run ``argv``; its stdout, wall time (s) and peak RSS (MB, the process and the
    children it waited for, as the kernel counts them for this one child).
    """
    start = time.monotonic()
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
    # wait4 gives this child's own rusage (RUSAGE_CHILDREN would mix every child so far)
    out_chunks, err_chunks = [], []
    import selectors
    sel = selectors.DefaultSelector()
    sel.register(proc.stdout, selectors.EVENT_READ)
    sel.register(proc.stderr, selectors.EVENT_READ)
    open_streams = 2
    while open_streams:
        for key, _ in sel.select():
            data = key.fileobj.read1(65536)
            if not data:
                sel.unregister(key.fileobj)
                open_streams -= 1
            (out_chunks if key.fileobj is proc.stdout else err_chunks).append(data)
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    wall = time.monotonic() - start
    if proc.returncode != 0:
        raise SystemExit(f'{" ".join(map(str, argv))} exited {proc.returncode}:\n'
                         + b''.join(err_chunks).decode()[-3000:])
    return b''.join(out_chunks).decode(), wall, usage.ru_maxrss / 1024.0


def ride(tmp: Path, name: str, duration_s: float, compression: str, env: dict) -> dict:
    bag = tmp / name
    out, wall, rss = run_measured(
        [str(VENV_BIN / 'afv-ride'), 'ride', '--profile', 'iso8608', '--road-class', 'D',
         '--speed-kmh', '30', '--duration-s', f'{duration_s:g}', '--record', str(bag),
         '--bag-compression', compression, '--json'], env)
    result = json.loads(out)
    size = sum(f.stat().st_size for f in bag.iterdir() if f.suffix == '.mcap')
    return {'bag': bag, 'bag_mb': size / 1e6, 'mb_per_s': size / 1e6 / duration_s,
            'rss_mb': rss, 'rtf': result['real_time_factor'], 'graph_wall_s': result['wall_s'],
            'wall_s': wall, 'seat': result['seat'], 'complete': result['complete']}


def read_back(bag: Path, mode: str, tmp: Path, env: dict) -> dict:
    out, wall, rss = run_measured([sys.executable, '-c', READ_BACK, mode, str(bag),
                                   str(tmp / f'{mode}.png')], env)
    result = json.loads(out)
    result['process_wall_s'], result['rss_mb'] = wall, rss
    return result


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--duration-s', type=float, default=HOUR_S,
                        help='simulated length of the long rides, s (default 3600: one hour)')
    parser.add_argument('--short-s', type=float, default=None,
                        help='length of the shorter zstd ride for the memory check, s '
                             '(default a quarter of --duration-s)')
    parser.add_argument('--keep', action='store_true', help='keep the bags (printed path)')
    args = parser.parse_args()
    short_s = args.short_s if args.short_s is not None else args.duration_s / 4
    env = dict(os.environ, MPLBACKEND='Agg', ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    env.setdefault('ROS_DOMAIN_ID', '79')
    tmp = Path(tempfile.mkdtemp(prefix='bench_long_ride_'))
    try:
        print(f'long rides: ISO 8608 class D, 30 km/h, fast mode, 1 kHz; {args.duration_s:g} s '
              f'and {short_s:g} s of simulated time; load {os.getloadavg()[0]:.1f} '
              f'on {os.cpu_count()} cores', flush=True)
        rides = {}
        for name, duration, compression in (('zstd', args.duration_s, 'zstd'),
                                            ('none', args.duration_s, 'none'),
                                            ('zstd_short', short_s, 'zstd')):
            r = rides[name] = ride(tmp, name, duration, compression, env)
            print(f'  {name:>10} {duration:7g} s: bag {r["bag_mb"]:8.1f} MB '
                  f'({r["mb_per_s"]:.3f} MB/s), peak RSS {r["rss_mb"]:6.1f} MB, RTF '
                  f'{r["rtf"]:.2f}, command {r["wall_s"]:6.1f} s wall (graph '
                  f'{r["graph_wall_s"]:.1f} s){"" if r["complete"] else ", INCOMPLETE"}',
                  flush=True)
        z, n, s = rides['zstd'], rides['none'], rides['zstd_short']
        same = z['seat'] == n['seat']
        print(f'\n1. zstd / none ({args.duration_s:g} s): bag size {z["bag_mb"] / n["bag_mb"]:.3f} '
              f'({n["bag_mb"] / z["bag_mb"]:.1f}x smaller), peak RSS '
              f'{z["rss_mb"] / n["rss_mb"]:.2f}, RTF {z["rtf"] / n["rtf"]:.2f}, command wall '
              f'{z["wall_s"] / n["wall_s"]:.2f}; seat figures identical: {same}')
        growth = z['rss_mb'] / s['rss_mb']
        growth_per_s = (z['rss_mb'] - s['rss_mb']) / (args.duration_s - short_s)   # MB/s
        print(f'2. peak RSS {args.duration_s:g} s / {short_s:g} s (zstd): {z["rss_mb"]:.1f} / '
              f'{s["rss_mb"]:.1f} MB = {growth:.2f} for {args.duration_s / short_s:.1f}x the '
              f'duration (growth {growth_per_s * 60:.2f} MB per simulated minute)')
        streamed = read_back(z['bag'], 'streamed', tmp, env)
        whole = read_back(z['bag'], 'whole', tmp, env)
        same_aw = abs(streamed['seat_weighted_rms'] - whole['seat_weighted_rms']) <= (
            1e-9 * abs(whole['seat_weighted_rms']))
        print(f'3. end-of-run read-back of the {args.duration_s:g} s zstd bag: streamed '
              f'{streamed["rss_mb"]:.1f} MB peak, {streamed["wall_s"]:.1f} s; whole arrays '
              f'(former) {whole["rss_mb"]:.1f} MB, {whole["wall_s"]:.1f} s; streamed / whole: '
              f'RSS {streamed["rss_mb"] / whole["rss_mb"]:.2f}, time '
              f'{streamed["wall_s"] / whole["wall_s"]:.2f}; same a_w: {same_aw}')
        hour = HOUR_S / args.duration_s
        label = ('measured' if hour == 1
                 else f'EXTRAPOLATED from {args.duration_s:g} s (x{hour:g})')
        print(f'\none hour ({label}):')
        for name, r in (('zstd', z), ('none', n)):
            # the zstd rides' growth (no short plain ride: the same graph at the same rate)
            rss = r['rss_mb'] + max(growth_per_s, 0.0) * (HOUR_S - args.duration_s)
            print(f'  {name}: bag {r["mb_per_s"] * HOUR_S / 1e3:.2f} GB, peak RSS '
                  f'{rss:.0f} MB (any growth measured in 2 carried on linearly), RTF '
                  f'{r["rtf"]:.2f}, graph {HOUR_S / r["rtf"] / 60:.1f} min wall')
        print(f'  issue 11 figures for comparison: {ISSUE_BAG_MB_PER_S * HOUR_S / 1e3:.2f} GB '
              f'per hour (1.1 MB/s), {ISSUE_PEAK_RSS_MB:.0f} MB peak for 10 minutes')
        if args.keep:
            print(f'bags kept in {tmp}')
    finally:
        if not args.keep:
            shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
