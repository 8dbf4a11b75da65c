#!/usr/bin/env python3
"""Benchmark of the live ride graph (issue 3).

1. Real-time factor (simulated seconds per wall second) of the composed graph at
   1 kHz in as-fast-as-possible mode: with and without the bag recorder, with the
   EventsExecutor (default) and the SingleThreadedExecutor. Target: >= 5.
   Baselines measured in the same run: (a) the raw rclpy pub/sub throughput of one
   small message type in one process, from which the best possible real-time factor
   for the graph's message count follows; (b) the model core alone (offline batch).
2. Latency terrain -> seat acceleration in real-time mode, per real-time tick size
   (terrain ``realtime_batch``, samples per tick): a probe node in the graph takes the wall
   time at which it receives the seat acceleration of each sample. End-to-end = that time
   minus the sample's stamp (its due time on the wall clock: includes the wait in the
   terrain's tick, transport, the model step); in-graph = that time minus the time the
   probe received the wheel input of the same stamp (the old measure, without the tick
   wait). Median and p99 of each, against the target (<= 0.5 ms median, <= 1 ms p99).
3. Where the time goes: a profiled fast run, its time split by category.
4. Separate processes (issue 15): terrain_node, dynamics_node and recorder_node started as
   ``ros2 run`` would, fast mode paced by the consumers' acknowledgements; its real-time
   factor (the terrain's first sample to the dynamics node's last step, from their log
   lines' wall-clock stamps) against the composed graph's with recorder, target: within
   20 % (ratio >= 0.8). ``--processes-only`` runs just this comparison.

Run:  .venv/bin/python bench/bench_graph.py [--duration 6] [--repeats 2] [--ticks 1 2 5 10]
      [--latency-duration 4] [--no-profile] [--processes-only]
DDS stays on the loopback (afv_interfaces.executables.localhost_only); the domain is
ROS_DOMAIN_ID or 77.
"""
from __future__ import annotations

import argparse
import cProfile
import os
import pstats
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from afv_interfaces.executables import localhost_only  # stdlib only: before rclpy loads

localhost_only()              # the loopback Fast DDS profile
os.environ.setdefault('ROS_DOMAIN_ID', '77')

import numpy as np  # noqa: E402
import rclpy  # noqa: E402
from rclpy.context import Context  # noqa: E402
from rclpy.experimental import EventsExecutor  # noqa: E402
from sensor_msgs.msg import Imu, JointState  # noqa: E402

from afv_interfaces import names  # noqa: E402
from afv_interfaces.qos import SIMULATION_CHAIN  # noqa: E402
from afv_ride.graph import run_graph  # noqa: E402
from afv_ride.run.offline import run_offline  # noqa: E402
from afv_ride.run.spec import RunSpec  # noqa: E402

TARGET_RTF = 5.0
TARGET_PROCESS_RATIO = 0.8     # separate processes: within 20 % of the composed graph
SRC = Path(__file__).resolve().parents[1] / 'src'
LOG_STAMP = re.compile(r'\[(\d+\.\d+)\]')
CDR_LE = b'\x00\x01'          # CDR encapsulation: plain CDR, little endian
TARGET_LATENCY_MEDIAN_S = 0.5e-3
TARGET_LATENCY_P99_S = 1.0e-3


def raw_throughput(n: int = 20000) -> float:
    """Messages/s one publisher -> one subscriber in one process (EventsExecutor)."""
    ctx = Context()
    rclpy.init(args=[], context=ctx, domain_id=int(os.environ['ROS_DOMAIN_ID']))
    try:
        node = rclpy.create_node('bench_throughput', context=ctx)
        got = []
        node.create_subscription(Imu, '/bench/imu', got.append, SIMULATION_CHAIN)
        pub = node.create_publisher(Imu, '/bench/imu', SIMULATION_CHAIN)
        ex = EventsExecutor(context=ctx)
        ex.add_node(node)
        msg = Imu()
        start = time.perf_counter()
        sent = 0
        while len(got) < n:
            while sent < n and sent - len(got) < 200:
                pub.publish(msg)
                sent += 1
            ex.spin_once(timeout_sec=0.01)
        rate = n / (time.perf_counter() - start)
        ex.shutdown()
        node.destroy_node()
        return rate
    finally:
        ctx.try_shutdown()


def fast_runs(spec: RunSpec, repeats: int) -> list[tuple[str, float, int]]:
    rows = []
    for label, record, executor in (('events + recorder', True, 'events'),
                                    ('events, no bag', False, 'events'),
                                    ('single-threaded + recorder', True, 'single')):
        best, messages = 0.0, 0
        for _ in range(repeats):
            tmp = Path(tempfile.mkdtemp(prefix='afv_bench_'))
            try:
                result = run_graph(spec, bag_path=str(tmp / 'bag') if record else None,
                                   executor=executor)
                best = max(best, result.real_time_factor)
                messages = sum(result.recorded.values()) if record else messages
            finally:
                shutil.rmtree(tmp, ignore_errors=True)
        rows.append((label, best, messages))
    return rows


def _log_time(text: str, pattern: str) -> float:
    """The wall-clock stamp of the first ROS log line of ``text`` matching ``pattern``."""
    for line in text.splitlines():
        if re.search(pattern, line):
            return float(LOG_STAMP.search(line).group(1))
    raise RuntimeError(f'no log line {pattern!r} in:\n{text[-2000:]}')


def process_run(duration_s: float) -> float:
    """Real-time factor of one fast run of the three executables as separate processes."""
    import yaml
    bin_dir = Path(sys.executable).parent
    tmp = Path(tempfile.mkdtemp(prefix='afv_bench_processes_'))
    try:
        terrain_file = tmp / 'terrain.yaml'
        terrain_file.write_text(yaml.safe_dump({'/**': {'ros__parameters': {
            'mode': 'fast', 'duration_s': duration_s, 'min_subscribers': 2,
            'start_delay_s': 0.2, 'exit_when_done': True}}}))
        topics = ('[terrain/wheel_inputs, terrain/status, dynamics/seat/imu, '
                  'dynamics/head/imu, dynamics/body_accelerations, dynamics/state, '
                  'dynamics/comfort, /diagnostics, /clock]')
        argvs = {
            'recorder': [bin_dir / 'recorder_node', '--ros-args', '--params-file',
                         SRC / 'afv_ride' / 'config' / 'recorder.yaml', '-p',
                         f'bag_path:={tmp / "bag"}', '-p', 'use_sim_time:=true', '-p',
                         'exit_when_done:=true', '-p', f'topics:={topics}'],
            'dynamics': [bin_dir / 'dynamics_node', '--ros-args', '--params-file',
                         SRC / 'afv_dynamics' / 'config' / 'dynamics.yaml', '-p',
                         'use_sim_time:=true', '-p', 'exit_when_done:=true'],
            'terrain': [bin_dir / 'terrain_node', '--ros-args', '--params-file', terrain_file],
        }
        env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
        procs = {name: subprocess.Popen([str(a) for a in argv], env=env, text=True,
                                        stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
                 for name, argv in argvs.items()}
        logs = {name: proc.communicate(timeout=600)[0] for name, proc in procs.items()}
        if any(proc.returncode for proc in procs.values()):
            raise RuntimeError(f'a process failed: {logs}')
        start = _log_time(logs['terrain'], r'\]: streaming ')
        end = _log_time(logs['dynamics'], r'the terrain is done and every sample')
        return duration_s / (end - start)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def process_comparison(spec: RunSpec, repeats: int) -> tuple[float, float]:
    """Best real-time factors: (separate processes, composed graph with recorder)."""
    processes = max(process_run(spec.duration_s) for _ in range(repeats))
    composed = 0.0
    for _ in range(repeats):
        tmp = Path(tempfile.mkdtemp(prefix='afv_bench_'))
        try:
            composed = max(composed, run_graph(spec, bag_path=str(tmp / 'bag')).real_time_factor)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
    return processes, composed


def print_process_comparison(spec: RunSpec, repeats: int) -> None:
    processes, composed = process_comparison(spec, repeats)
    ratio = processes / composed
    print(f'fast mode, separate processes (acknowledgement flow control) vs composed graph '
          f'with recorder, {spec.duration_s:g} s, best of {repeats}:')
    print(f'  separate processes RTF {processes:.2f}, composed RTF {composed:.2f}, ratio '
          f'{ratio:.2f} ({"PASS" if ratio >= TARGET_PROCESS_RATIO else "MISS"} against '
          f'>= {TARGET_PROCESS_RATIO:g}: within 20 %)')


def cdr_stamp_ns(data: bytes) -> int:
    """header.stamp of a serialised message whose first field is a std_msgs/Header."""
    if data[:2] != CDR_LE:
        raise ValueError(f'expected a little-endian CDR message, got encapsulation {data[:4]!r}')
    sec, nanosec = struct.unpack_from('<iI', data, 4)
    return sec * 1_000_000_000 + nanosec


def latency(spec: RunSpec, realtime_batch: int) -> tuple[np.ndarray, np.ndarray]:
    """(end-to-end, in-graph) latencies (s) of every sample of a real-time run."""
    seen_input: dict[int, int] = {}
    end_to_end: list[int] = []
    in_graph: list[int] = []

    def probe(ctx):
        node = rclpy.create_node('bench_latency_probe', context=ctx)

        # Raw (serialised) messages: the probe reads only the header stamp, so that it costs
        # the graph it measures as little as it can (a JointState deserialised ~50 us).
        def on_input(data: bytes) -> None:
            seen_input[cdr_stamp_ns(data)] = time.perf_counter_ns()

        def on_seat(data: bytes) -> None:
            now_wall, now = time.time_ns(), time.perf_counter_ns()
            stamp_ns = cdr_stamp_ns(data)
            # Real-time stamps are the samples' due times on the system clock.
            end_to_end.append(now_wall - stamp_ns)
            received = seen_input.pop(stamp_ns, None)
            if received is not None:
                in_graph.append(now - received)

        node.create_subscription(JointState, names.WHEEL_INPUTS, on_input,
                                 SIMULATION_CHAIN, raw=True)
        node.create_subscription(Imu, names.SEAT_IMU, on_seat, SIMULATION_CHAIN,
                                 raw=True)
        return [node]

    run_graph(spec, bag_path=None, mode='realtime', extra_nodes=probe,
              terrain_parameters={'realtime_batch': realtime_batch})
    return np.array(end_to_end) * 1e-9, np.array(in_graph) * 1e-9


def latency_rows(spec: RunSpec, ticks: list[int]) -> list[tuple[int, np.ndarray, np.ndarray]]:
    return [(batch, *latency(spec, batch)) for batch in ticks]


def _us(seconds: float) -> str:
    return f'{seconds * 1e6:6.0f} us'


CATEGORIES = (
    ('rclpy executor (wait, take, deserialise, dispatch)', ('spin_once', 'executors.py',
                                                           'events_executor')),
    ('rclpy publish (serialise, DDS write)', ('publish',)),
    ('message objects (construct, fill)', ('/msg/_',)),
    ('bag writing (rosbags MCAP)', ('rosbags', 'bags/writer.py', 'recorder_node.py')),
    ('model stepping (numpy)', ('stepper.py', 'stream.py', 'numpy', 'comfort/')),
    ('node glue (callbacks, conversions)', ('dynamics_node.py', 'terrain_node.py',
                                            'messages.py', 'wheels.py', 'profiles/')),
    ('rclpy clocks and time objects', ('rclpy/clock.py', 'rclpy/time.py', 'rclpy/context.py',
                                       'get_now')),
    ('start-up and reading the bag back', ('importlib', 'builtins.exec', 'from_bag',
                                           'deserialize_cdr', 'ruamel', 'marshal', 'posixpath',
                                           '_imp.')),
)


def profile(spec: RunSpec) -> list[tuple[str, float]]:
    tmp = Path(tempfile.mkdtemp(prefix='afv_bench_'))
    profiler = cProfile.Profile()
    try:
        profiler.enable()
        run_graph(spec, bag_path=str(tmp / 'bag'))
        profiler.disable()
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    stats = pstats.Stats(profiler).stats
    totals = {name: 0.0 for name, _ in CATEGORIES}
    totals['other'] = 0.0
    for (filename, _, function), (_, _, tottime, _, _) in stats.items():
        where = f'{filename}:{function}'
        for name, keys in CATEGORIES:
            if any(k in where for k in keys):
                totals[name] += tottime
                break
        else:
            totals['other'] += tottime
    grand = sum(totals.values())
    return sorted(((k, v / grand) for k, v in totals.items()), key=lambda kv: -kv[1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--duration', type=float, default=6.0, help='simulated seconds per run')
    parser.add_argument('--repeats', type=int, default=2)
    parser.add_argument('--ticks', type=int, nargs='+', default=[1, 2, 5, 10],
                        help='real-time tick sizes (terrain realtime_batch) to measure')
    parser.add_argument('--latency-duration', type=float, default=4.0,
                        help='simulated seconds per real-time latency run')
    parser.add_argument('--no-profile', action='store_true', help='skip the profiled run')
    parser.add_argument('--processes-only', action='store_true',
                        help='only separate processes vs composed graph (fast mode)')
    args = parser.parse_args()
    spec = RunSpec.of(duration_s=args.duration)
    if args.processes_only:
        print_process_comparison(spec, args.repeats)
        return
    samples = int(round(args.duration * spec.sample_rate_hz))

    t0 = time.perf_counter()
    run_offline(spec)
    offline_s = time.perf_counter() - t0
    throughput = raw_throughput()
    rows = fast_runs(spec, args.repeats)
    print(f'AFV Ride graph benchmark: paper track, 40 km/h, {args.duration:g} s at 1 kHz '
          f'({samples} samples), {os.cpu_count()} cores')
    print(f'baseline: model core alone (offline batch) {offline_s * 1e3:.1f} ms = real-time '
          f'factor {args.duration / offline_s:.0f}')
    print(f'baseline: raw rclpy pub->sub in one process {throughput:,.0f} messages/s')
    print()
    print(f'{"configuration":30s} {"RTF":>6s} {"vs target":>9s} {"vs raw bound":>12s}')
    for label, rtf, messages in rows:
        # Each input sample costs: 1 wheel input (2 deliveries: dynamics, recorder), seat and
        # head accelerations (1 delivery each), 0.2 state/body messages: the bound is the
        # raw message rate divided by the deliveries per simulated second.
        per_sample = (messages / samples) if messages else 3.2
        bound = throughput / (per_sample * spec.sample_rate_hz)
        verdict = 'PASS' if rtf >= TARGET_RTF else 'MISS'
        print(f'{label:30s} {rtf:6.2f} {rtf / TARGET_RTF:8.2f}x {rtf / bound:11.2f}x  {verdict}')
    print()
    rate = spec.sample_rate_hz
    print(f'latency terrain -> seat acceleration, real-time mode, '
          f'{args.latency_duration:g} s at {rate:g} Hz per tick size (target: median <= '
          f'{TARGET_LATENCY_MEDIAN_S * 1e3:g} ms, p99 <= {TARGET_LATENCY_P99_S * 1e3:g} ms, '
          'end to end):')
    print(f'{"realtime_batch":>14s} {"tick":>7s} {"samples":>7s}  '
          f'{"end-to-end median/p99/max":>27s}  {"in-graph median/p99":>20s}')
    for batch, e2e, inside in latency_rows(RunSpec.of(duration_s=args.latency_duration),
                                           args.ticks):
        verdict = ('PASS' if np.median(e2e) <= TARGET_LATENCY_MEDIAN_S
                   and np.percentile(e2e, 99) <= TARGET_LATENCY_P99_S else 'MISS')
        print(f'{batch:14d} {batch / rate * 1e3:5.1f}ms {e2e.size:7d}  '
              f'{_us(np.median(e2e))} / {_us(np.percentile(e2e, 99))} / {_us(e2e.max())}  '
              f'{_us(np.median(inside))} / {_us(np.percentile(inside, 99))}  {verdict}')
    fast_rtf = max(rtf for _, rtf, _ in rows)
    print(f'fast mode in the same run: best real-time factor {fast_rtf:.2f} '
          f'({"PASS" if fast_rtf >= TARGET_RTF else "MISS"} against >= {TARGET_RTF:g})')
    print()
    print_process_comparison(spec, args.repeats)
    if args.no_profile:
        return
    print()
    print('where the time goes (profiled fast run with recorder, share of Python-visible time):')
    for name, share in profile(spec):
        print(f'  {share * 100:5.1f} %  {name}')
    print('The graph is bounded by rclpy per-message overhead (executor dispatch and publish), '
          'not by the model: the core steps the same record in a few ms.')


if __name__ == '__main__':
    main()
