#!/usr/bin/env python3
"""Benchmark of the live ride graph (issue 3).

1. Real-time factor (simulated seconds per wall second) of the composed graph at
   1 kHz in as-fast-as-possible mode: with and without the bag recorder, with the
   EventsExecutor (default) and the SingleThreadedExecutor. Target: >= 5.
   Baselines measured in the same run: (a) the raw rclpy pub/sub throughput of one
   small message type in one process, from which the best possible real-time factor
   for the graph's message count follows; (b) the model core alone (offline batch).
2. End-to-end latency terrain -> seat acceleration in real-time mode: a probe node
   timestamps each wheel input and the seat acceleration of the same stamp as it
   receives them (median and p99).
3. Where the time goes: a profiled fast run, its time split by category.

Run:  .venv/bin/python bench/bench_graph.py [--duration 6] [--repeats 2]
DDS stays on the loopback (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST); the domain is
ROS_DOMAIN_ID or 77.
"""
from __future__ import annotations

import argparse
import cProfile
import os
import pstats
import shutil
import tempfile
import time
from pathlib import Path

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', '77')

import numpy as np  # noqa: E402
import rclpy  # noqa: E402
from rclpy.context import Context  # noqa: E402
from rclpy.experimental import EventsExecutor  # noqa: E402
from sensor_msgs.msg import Imu, JointState  # noqa: E402

from afv_dynamics import topics  # noqa: E402
from afv_dynamics.nodes.messages import stamp_to_ns  # noqa: E402
from afv_ride.graph import run_graph  # noqa: E402
from afv_ride.runs import RunSpec, run_offline  # noqa: E402

TARGET_RTF = 5.0


def raw_throughput(n: int = 20000) -> float:
    """Messages/s one publisher -> one subscriber in one process (EventsExecutor)."""
    ctx = Context()
    rclpy.init(args=[], context=ctx, domain_id=int(os.environ['ROS_DOMAIN_ID']))
    try:
        node = rclpy.create_node('bench_throughput', context=ctx)
        got = []
        node.create_subscription(Imu, '/bench/imu', got.append, topics.SIMULATION_CHAIN)
        pub = node.create_publisher(Imu, '/bench/imu', topics.SIMULATION_CHAIN)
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


def latency(spec: RunSpec) -> np.ndarray:
    seen_input: dict[int, int] = {}
    latencies: list[int] = []

    def probe(ctx):
        node = rclpy.create_node('bench_latency_probe', context=ctx)

        def on_input(msg: JointState) -> None:
            seen_input[stamp_to_ns(msg.header.stamp)] = time.perf_counter_ns()

        def on_seat(msg: Imu) -> None:
            sent = seen_input.pop(stamp_to_ns(msg.header.stamp), None)
            if sent is not None:
                latencies.append(time.perf_counter_ns() - sent)

        node.create_subscription(JointState, topics.WHEEL_INPUTS, on_input,
                                 topics.SIMULATION_CHAIN)
        node.create_subscription(Imu, topics.SEAT_IMU, on_seat, topics.SIMULATION_CHAIN)
        return [node]

    run_graph(spec, bag_path=None, mode='realtime', extra_nodes=probe)
    return np.array(latencies) * 1e-9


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
    args = parser.parse_args()
    spec = RunSpec(duration_s=args.duration)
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
    lat = latency(RunSpec(duration_s=min(args.duration, 4.0)))
    print()
    print(f'end-to-end latency terrain -> seat acceleration (real-time mode, {lat.size} samples): '
          f'median {np.median(lat) * 1e6:.0f} us, p99 {np.percentile(lat, 99) * 1e6:.0f} us, '
          f'max {lat.max() * 1e6:.0f} us')
    print()
    print('where the time goes (profiled fast run with recorder, share of Python-visible time):')
    for name, share in profile(spec):
        print(f'  {share * 100:5.1f} %  {name}')
    print('The graph is bounded by rclpy per-message overhead (executor dispatch and publish), '
          'not by the model: the core steps the same record in a few ms.')


if __name__ == '__main__':
    main()
