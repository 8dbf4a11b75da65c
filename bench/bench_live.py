#!/usr/bin/env python3
"""Benchmark of the live view (issue 11): does a viewer slow the graph?

The composed ride graph at 1 kHz with the recorder (as `afv-ride ride`), in
as-fast-as-possible mode, in five configurations measured in the same run:

1. no live view (the baseline);
2. ``--live``, no client connected;
3. a client subscribed to every topic that reads everything (what the Foxglove app does);
4. a client subscribed to every topic that never reads (a stalled or frozen viewer:
   its socket fills, the server drops; 4 KiB receive buffer);
5. a client subscribed to every topic that vanishes (socket closed without a close
   handshake) once the first data came.

For each: real-time factor (best of ``--repeats``, round robin), messages handed to the server, and
for the reading client the share it received. Then the same in real-time mode for 1 and 4:
how far the model's output lagged the wall clock (p95, max), the figure a seat rig sees.
Clients connect and subscribe before the terrain starts (``live_wait``), so every message of
the run goes through the server. Targets: none beyond the graph's own (RTF >= 5); the
figures say what a viewer costs.

Run:  .venv/bin/python bench/bench_live.py [--duration 6] [--repeats 2]
Loopback only (DDS and the WebSocket server on 127.0.0.1); domain ROS_DOMAIN_ID or 78.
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

from afv_interfaces.executables import localhost_only  # stdlib only: before rclpy loads

localhost_only()
os.environ.setdefault('ROS_DOMAIN_ID', '78')

from afv_ride.graph import run_graph  # noqa: E402
from afv_ride.live import LiveServer  # noqa: E402
from afv_ride.live.testing import FoxgloveTestClient  # noqa: E402
from afv_ride.run.spec import RunSpec  # noqa: E402

TARGET_RTF = 5.0
#: What the client waits for before it subscribes: the dynamics node's topics (the terrain's
#: appear once the ride starts; the client subscribes to whatever is advertised by then).
FIRST_TOPICS = ['/dynamics/seat/imu', '/dynamics/head/imu', '/dynamics/state',
                '/dynamics/body_accelerations']


def run_viewer(url: str, behaviour: str) -> None:
    """The client, in its own process as a viewer is (no GIL shared with the graph):
    ``reads`` everything, ``stalls`` (never reads), or ``vanishes``. Prints what it got.
    """
    out = {'received': 0, 'error': None}
    try:
        client = FoxgloveTestClient(url, receive_buffer_bytes=None if behaviour == 'reads'
                                    else 4096)
        if not client.wait_for_channels(FIRST_TOPICS, timeout=120.0):
            raise RuntimeError('channels not advertised')
        client.subscribe(sorted(client.got.channels))
        if behaviour == 'vanishes':
            # the ride has started once data flows: then the socket goes, without a close
            # handshake (a killed viewer)
            client.read_until(lambda got: got.messages, 120.0)
            client.ws.socket.close()
        elif behaviour == 'reads':
            client.read_until(lambda got: got.closed, 3600.0)
        else:
            sys.stdin.read()            # until the benchmark closes our stdin
        out['received'] = sum(len(v) for v in client.got.messages.values())
    except Exception as exc:           # noqa: BLE001 - reported with the figures
        out['error'] = repr(exc)
    print(json.dumps(out), flush=True)


def one_run(spec: RunSpec, mode: str, viewer: str | None, live_on: bool):
    """One ride; returns its GraphRun and what the client said (None without one)."""
    tmp = Path(tempfile.mkdtemp(prefix='afv_bench_live_'))
    try:
        if not live_on:
            cpu = time.process_time()
            result = run_graph(spec, bag_path=str(tmp / 'bag'), mode=mode)
            result.cpu_s = time.process_time() - cpu
            return result, None
        with LiveServer('127.0.0.1', 0) as live:
            client = None
            if viewer is not None:
                client = subprocess.Popen([sys.executable, __file__, '--client', live.url,
                                           viewer], stdin=subprocess.PIPE,
                                          stdout=subprocess.PIPE, text=True)
            try:
                cpu = time.process_time()
                result = run_graph(spec, bag_path=str(tmp / 'bag'), mode=mode, live=live,
                                   live_wait=viewer is not None)
                result.cpu_s = time.process_time() - cpu    # every thread: the SDK's too
            finally:
                if client is not None:
                    client.stdin.close()
        got = None
        if client is not None:
            output = client.stdout.read()
            client.wait(timeout=120)
            got = json.loads(output or '{"error": "no output"}')
        return result, got
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


CONFIGURATIONS = (('no live view', False, None), ('--live, no client', True, None),
                  ('client reading everything', True, 'reads'),
                  ('client that never reads', True, 'stalls'),
                  ('client that vanished', True, 'vanishes'))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--duration', type=float, default=6.0, help='simulated seconds per run')
    parser.add_argument('--repeats', type=int, default=2)
    parser.add_argument('--client', nargs=2, metavar=('URL', 'BEHAVIOUR'),
                        help=argparse.SUPPRESS)      # the viewer process
    args = parser.parse_args()
    if args.client:
        run_viewer(*args.client)
        return
    spec = RunSpec.of(duration_s=args.duration)
    print(f'AFV Ride live view benchmark: paper track, 40 km/h, {args.duration:g} s at 1 kHz, '
          f'recorder on, {os.cpu_count()} cores, best of {args.repeats}')
    print()
    print(f'{"fast mode":28s} {"RTF":>6s} {"vs none":>8s} {"CPU s/sim s":>11s} {"vs none":>8s} '
          f'{"sent":>8s} {"received":>9s}  complete')
    # Round robin over the configurations, best of the repeats: the load of a shared
    # machine drifts, and each configuration sees the same drift.
    best = {label: (0.0, 0, None, None) for label, _, _ in CONFIGURATIONS}
    complete = {label: True for label, _, _ in CONFIGURATIONS}
    cpu = {label: float('inf') for label, _, _ in CONFIGURATIONS}
    for _ in range(args.repeats):
        for label, live_on, viewer in CONFIGURATIONS:
            result, client = one_run(spec, 'fast', viewer, live_on)
            complete[label] &= result.complete
            cpu[label] = min(cpu[label], result.cpu_s / args.duration)
            if result.real_time_factor > best[label][0]:
                best[label] = (result.real_time_factor, sum(result.live.values()),
                               client['received'] if viewer == 'reads' else None,
                               client and client['error'])
    baseline = best[CONFIGURATIONS[0][0]][0]
    cpu_baseline = cpu[CONFIGURATIONS[0][0]]
    for label, _, _ in CONFIGURATIONS:
        rtf, sent, received, error = best[label]
        share = '' if received is None else f'{received / max(sent, 1) * 100:8.1f}%'
        print(f'{label:28s} {rtf:6.2f} {rtf / baseline:7.2f}x {cpu[label]:11.3f} '
              f'{cpu[label] / cpu_baseline:7.2f}x {sent:8d} {share:>9s}  {complete[label]}'
              + (f'  ({error})' if error else ''))
    print('(CPU s/sim s: CPU time of the graph process, every thread, per simulated second; '
          'the least of the repeats: less sensitive to the load of a shared machine)')
    print()
    short = RunSpec.of(duration_s=min(args.duration, 4.0))
    print(f'real-time mode ({short.duration_s:g} s): lag of the seat output behind the wall clock')
    lags: dict[str, list] = {CONFIGURATIONS[0][0]: [], CONFIGURATIONS[3][0]: []}
    for _ in range(args.repeats):
        for label, live_on, viewer in (CONFIGURATIONS[0], CONFIGURATIONS[3]):
            result, _ = one_run(short, 'realtime', viewer, live_on)
            lags[label].append((result.lag, sum(result.live.values())))
    for label, runs in lags.items():
        p95 = sorted(lag['p95_s'] * 1e3 for lag, _ in runs)
        worst = max(lag['max_s'] for lag, _ in runs) * 1e3
        over = sum(lag['over_limit'] for lag, _ in runs)
        samples = sum(lag['samples'] for lag, _ in runs)
        print(f'  {label:28s} p95 median {p95[len(p95) // 2]:6.2f} ms, {p95[0]:6.2f} .. '
              f'{p95[-1]:6.2f} ms over {len(runs)} runs, '
              f'max {worst:6.2f} ms, {over} of {samples} samples over '
              f'{runs[0][0]["limit_s"] * 1e3:.0f} ms; {runs[-1][1]} messages sent per run')
    print()
    print(f'Target for the graph: RTF >= {TARGET_RTF:g} (bench_graph.py). A viewer costs the '
          "graph the live subscriptions' callbacks on the executor thread, never a wait on "
          'the socket: the SDK queues per client and drops the oldest.')


if __name__ == '__main__':
    main()
