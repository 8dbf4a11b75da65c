"""``afv-ride simulate``: offline batch run of the model core on a road."""
from __future__ import annotations

import argparse

from afv_ride.cli.common import Subparsers, add_json_flag, emit_json, print_table
from afv_ride.runs import (
    FIGURE_HEADER,
    add_run_options,
    check_output_file,
    figure_rows,
    plot_run,
    run_figures,
    run_offline,
    spec_from_args,
)


def register(sub: Subparsers) -> None:
    parser = sub.add_parser(
        'simulate', help='offline batch run of the 14-dof model on a road (no ROS)',
        description='Simulate the vehicle-occupant model on a road profile with the exact '
                    '(matrix-exponential, first-order-hold) batch stepper and report the seat '
                    'and head vertical acceleration: peak, r.m.s. and ISO 2631-1 Wk figures.')
    add_run_options(parser)      # --preset and the model options too
    parser.add_argument('--png', help='save seat and head acceleration vs time to this PNG')
    add_json_flag(parser)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    spec = spec_from_args(args, batch=True)
    check_output_file(args.png, '--png')
    inputs, result = run_offline(spec)
    series = {name: result.output(name) for name in ('seat.acceleration', 'head.acceleration')}
    figures = run_figures(inputs.time, series, spec.sample_rate_hz)
    if args.png:
        plot_run(args.png, inputs.time, series,
                 f'{spec.profile} at {spec.speed_kmh:g} km/h, preset {spec.preset} (offline)')
    payload = {'run': spec.describe(), **figures, 'png': args.png}
    if args.json:
        emit_json(payload)
        return 0
    duration = (len(inputs) - 1) / spec.sample_rate_hz     # duration 0 = the whole pass
    print(f'{spec.profile} at {spec.speed_kmh:g} km/h for {duration:.3f} s, preset '
          f'{spec.preset}, input mode {spec.input_mode}, {len(inputs)} samples')
    print_table(figure_rows(figures), FIGURE_HEADER)
    if args.png:
        print(f'plot: {args.png}')
    return 0
