#!/usr/bin/env python3
"""Benchmark of the end-of-run read-back: CDR field places (numpy) against deserialize_cdr.

Writes a bag shaped like a ride's outputs (seat and head ``sensor_msgs/msg/Imu`` at
1 kHz each, ``--duration-s`` of them; default 600 s, the issue's 10-minute ride: 1.2
million messages) and reads ``linear_acceleration.z`` by header stamp back with
``afv_data.bags.reader.iter_series_blocks`` (what ``afv-ride ride`` does at its end),
once with the field places derived from the type store (``afv_data.bags.cdr_fields``,
the default) and once with every message deserialised by rosbags' ``deserialize_cdr``
(the places switched off). Prints the CPU seconds of each (best of ``--repeats``), their
ratio, and checks both give the same arrays. Timings are noisy on a shared machine.

Run:  .venv/bin/python bench/bench_series_decode.py [--duration-s 600] [--repeats 3]
"""
from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

RATE_HZ = 1000
TOPICS = ('/seat/imu', '/head/imu')
BLOCK = 4096


def write_bag(path: Path, duration_s: float) -> int:
    from afv_data.bags import BagWriter
    from afv_data.bags.messages import imu_bytes
    n = int(duration_s * RATE_HZ)
    rng = np.random.default_rng(1)
    with BagWriter(path) as writer:
        for topic in TOPICS:
            writer.add_topic(topic, 'sensor_msgs/msg/Imu')
        for start in range(0, n, BLOCK):
            k = min(BLOCK, n - start)
            stamps = 10**9 + np.arange(start, start + k, dtype=np.int64) * 10**6
            for topic in TOPICS:
                raws = [imu_bytes(int(s), float(a), topic.strip('/').replace('/', '_'))
                        for s, a in zip(stamps[:64], rng.normal(size=64), strict=True)]
                data = b''.join(raws[i % 64] for i in range(k))   # 64 distinct messages
                writer.write_block(topic, stamps, data, len(raws[0]))
    return n * len(TOPICS)


def read_back(bag: Path) -> tuple[float, dict[str, np.ndarray]]:
    from afv_data.bags.reader import iter_series_blocks
    start = time.process_time()
    values: dict[str, list] = {t: [] for t in TOPICS}
    for block in iter_series_blocks(bag, TOPICS, 'linear_acceleration.z'):
        values[block.topic].append(block.values)
    return time.process_time() - start, {t: np.concatenate(v) for t, v in values.items()}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--duration-s', type=float, default=600.0)
    parser.add_argument('--repeats', type=int, default=3)
    args = parser.parse_args()
    import afv_data.bags.reader as reader
    tmp = Path(tempfile.mkdtemp(prefix='bench_series_decode_'))
    try:
        bag = tmp / 'ride'
        messages = write_bag(bag, args.duration_s)
        size = sum(f.stat().st_size for f in bag.glob('*.mcap')) / 1e6
        print(f'{messages} Imu messages ({args.duration_s:g} s at {RATE_HZ} Hz on '
              f'{len(TOPICS)} topics), bag {size:.1f} MB')
        placed = min(read_back(bag)[0] for _ in range(args.repeats))
        _, want = read_back(bag)
        real = reader.field_layout
        reader.field_layout = lambda *a: None      # every message through deserialize_cdr
        try:
            runs = [read_back(bag) for _ in range(args.repeats)]
        finally:
            reader.field_layout = real
        deserialised = min(t for t, _ in runs)
        same = all(np.array_equal(want[t], runs[0][1][t]) for t in TOPICS)
        print(f'read-back CPU s: field places {placed:.2f}, deserialize_cdr {deserialised:.2f}'
              f' (ratio deserialize_cdr / places {deserialised / placed:.2f}); '
              f'{"same" if same else "DIFFERENT"} values')
        return 0 if same else 1
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == '__main__':
    raise SystemExit(main())
