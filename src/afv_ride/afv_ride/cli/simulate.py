"""``afv-ride simulate``: offline batch run of the model core on a road."""
from __future__ import annotations

import argparse

import numpy as np

from afv_dynamics.model.statespace import MODELS, equilibrium_state
from afv_ride.cli.common import (
    FIGURE_HEADER,
    Subparsers,
    add_json_flag,
    emit_json,
    figure_rows,
    print_table,
)
from afv_ride.cli.run_options import add_run_options, check_output_file, spec_from_args
from afv_ride.run.figures import run_figures
from afv_ride.run.plot import plot_run


def register(sub: Subparsers) -> None:
    parser = sub.add_parser(
        'simulate', help='offline batch run of the 14-dof model on a road (no ROS)',
        description='Simulate the vehicle-occupant model on a road profile with the exact '
                    '(matrix-exponential, first-order-hold) batch stepper and report the seat '
                    'and head vertical acceleration: peak, r.m.s. and ISO 2631-1 Wk figures.')
    add_run_options(parser)      # --preset and the model options too
    parser.add_argument(
        '--model', choices=MODELS, default=MODELS[0],
        help="'linear': the paper's model (default); 'nonlinear': track pads that push but "
             'never pull (wheel lift-off) and the bump and rebound stops of the preset')
    parser.add_argument('--png', help='save seat and head acceleration vs time to this PNG')
    add_json_flag(parser)
    parser.set_defaults(func=run)


VALIDITY_HEADER = ['station', 'x m', 'static load N', 'min load N', 'lift-off %',
                   'peak jounce m', 'peak rebound m']


def run(args: argparse.Namespace) -> int:
    # the steppers (scipy.linalg): imported when a run is simulated, not by --help
    from afv_dynamics.model.nonlinear import simulate_nonlinear
    from afv_dynamics.model.stepper import simulate
    from afv_dynamics.model.validity import (
        static_wheel_loads,
        station_series,
        validity_figures,
        warning_lines,
    )
    spec = spec_from_args(args, batch=True)
    check_output_file(args.png, '--png')
    params = spec.params()
    inputs = spec.wheel_inputs(params)
    model = spec.build_model()
    # Run-in: a road whose first elevation is not zero (random roads, CSV profiles) would
    # meet the model at rest with a step at t = 0; start in equilibrium on it instead.
    first = inputs.displacement[0]
    x0 = equilibrium_state(model, first)
    if args.model == 'linear':
        result = simulate(model, inputs.time, inputs.displacement, inputs.velocity, x0=x0)
        travel, load = station_series(model, result.states,
                                      np.hstack([inputs.displacement, inputs.velocity]))
        load = load + static_wheel_loads(model.params)
        stepper = None
    else:
        result = simulate_nonlinear(model, inputs.time, inputs.displacement, inputs.velocity,
                                    x0=x0)
        travel, load = result.travel, result.wheel_load
        stepper = result.stats.to_dict()
    validity = validity_figures(inputs.time, travel, load, model.params)
    series = {name: result.output(name) for name in ('seat.acceleration', 'head.acceleration')}
    figures = run_figures(series, spec.sample_rate_hz)
    if args.png:
        plot_run(args.png, inputs.time, series,
                 f'{spec.profile} at {spec.speed_kmh:g} km/h, preset {spec.preset} (offline)')
    start = {'state': 'equilibrium' if np.any(first) else 'rest',
             'first_elevation_m': first.tolist()}
    payload = {'run': spec.describe(), 'model': args.model, 'start': start, **figures,
               'validity': validity, 'stepper': stepper, 'png': args.png}
    if args.json:
        emit_json(payload)
        return 0
    duration = (len(inputs) - 1) / spec.sample_rate_hz     # duration 0 = the whole pass
    print(f'{spec.profile} at {spec.speed_kmh:g} km/h for {duration:.3f} s, preset '
          f'{spec.preset}, input mode {spec.input_mode}, {args.model} model, '
          f'{len(inputs)} samples')
    if start['state'] == 'equilibrium':
        print(f'run-in: the road starts at {np.abs(first).max():.4f} m (largest of the wheels); '
              'the model starts at rest in static equilibrium on it (no step at t = 0)')
    print_table(figure_rows(figures), FIGURE_HEADER)
    print_table([[str(st['station']), f'{st["x_m"]:+.2f}', f'{st["static_load_n"]:.0f}',
                  f'{st["min_load_n"]:.0f}', f'{100 * st["lift_off_fraction"]:.2f}',
                  f'{st["peak_jounce_m"]:.4f}', f'{st["peak_rebound_m"]:.4f}']
                 for st in validity['stations']], VALIDITY_HEADER)
    for line in warning_lines(validity, args.model):
        print(line)
    if args.png:
        print(f'plot: {args.png}')
    return 0
