"""Benchmark of the CLI's start-up: CPU time of ``afv-ride --help`` and of every
``afv-ride COMMAND --help`` (issue 18: under 0.5 s of CPU each).

Each command line runs as a fresh process of the installed console script (``afv-ride``
beside this interpreter), its CPU time (user + system) read from
``resource.getrusage(RUSAGE_CHILDREN)`` around it, with two baselines measured in the same
run: ``python -c pass`` (the interpreter alone) and ``python -c "import rclpy"`` (what the
issue compares with). Rows are interleaved over ``--repeats`` rounds (the 2 cores are shared:
load changes over time) and the minimum of each is printed, with the ratios to both
baselines and PASS/MISS against the 0.5 s target (information only). The commands are walked
from the parser itself. ~10-20 s.

    .venv/bin/python bench/bench_cli_startup.py [--repeats 5]
"""
from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import time
from pathlib import Path

from afv_ride.cli.main import build_parser, walk_commands

TARGET_CPU_S = 0.5


def cpu_and_wall(cmd: list[str]) -> tuple[float, float]:
    """CPU seconds (user + system) and wall seconds of one run of ``cmd`` to its end."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f'{" ".join(cmd)} failed ({done.returncode}):\n{done.stderr}')
    return (after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime), wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--repeats', type=int, default=5, help='rounds (default 5; min kept)')
    args = parser.parse_args()
    exe = str(Path(sys.executable).parent / 'afv-ride')
    commands = [(), *sorted({argv for argv, _ in walk_commands(build_parser())})]
    rows = {'python -c pass': [sys.executable, '-c', 'pass'],
            'python -c "import rclpy"': [sys.executable, '-c', 'import rclpy'],
            **{f'afv-ride {" ".join(argv)} --help'.replace('  ', ' '): [exe, *argv, '--help']
               for argv in commands}}
    best: dict[str, list[float]] = {label: [float('inf'), float('inf')] for label in rows}
    for _ in range(max(1, args.repeats)):
        for label, cmd in rows.items():
            cpu, wall = cpu_and_wall(cmd)
            best[label] = [min(best[label][0], cpu), min(best[label][1], wall)]
    bare, rclpy = best['python -c pass'][0], best['python -c "import rclpy"'][0]
    width = max(map(len, rows))
    print(f'{args.repeats} round(s), min of each; CPU = user + system of the process '
          '(the machine is shared: repeat)')
    print(f'{"command":<{width}} {"cpu s":>6} {"wall s":>6} {"/ rclpy":>7} {"/ pass":>6}  '
          f'target {TARGET_CPU_S} s CPU')
    slowest = 0.0
    for label, (cpu, wall) in best.items():
        command = label.startswith('afv-ride')
        verdict = ('PASS' if cpu < TARGET_CPU_S else 'MISS') if command else ''
        if command:
            slowest = max(slowest, cpu)
        print(f'{label:<{width}} {cpu:>6.3f} {wall:>6.3f} {cpu / rclpy:>7.2f} {cpu / bare:>6.1f}  '
              f'{verdict}')
    verdict = 'PASS' if slowest < TARGET_CPU_S else 'MISS'
    print(f'{verdict}: slowest --help {slowest:.3f} s CPU (target < {TARGET_CPU_S} s; '
          f'{slowest / rclpy:.2f}x python -c "import rclpy") (information only)')


if __name__ == '__main__':
    main()
