"""``afv-ride ride-limit``: the ride-limiting speed (NRMM's 6 W and 2.5 g criteria).

Random terrain (``--road-class``, ``--rms-elevation-m``): the speed at which the seat's
average vertical absorbed power (default 6 W) or its ISO 2631-1 Wk-weighted r.m.s. a_w
reaches the limit, computed in the frequency domain (exact for a stationary Gaussian road
and the linear model). Discrete obstacle (``--obstacle-height-m``): the speed at which the
low-passed peak seat acceleration over a half-round reaches 2.5 g, by time-domain runs.
Both scan a speed grid and bisect the first crossing to 0.1 km/h
(:mod:`afv_mobility.ride_limits`).
"""
from __future__ import annotations

import argparse
from typing import TYPE_CHECKING, Any

from afv_dynamics.settings import ModelSettings
from afv_interfaces.errors import user_path
from afv_interfaces.specs import add_options
from afv_ride.cli.common import CliError, Subparsers, add_json_flag, emit_json, print_table
from afv_ride.cli.run_options import OPTION_NAMES, check_output_file, settings_from_args

if TYPE_CHECKING:  # the ride-limit core is imported when the subcommand runs
    from afv_mobility.ride_limits import ObstacleCase, RandomRoadCase

#: Option names of the case fields, for the errors (VehicleSpec's seat fields are named as
#: ModelParams.with_seat names them).
LABELS = {**OPTION_NAMES, 'lowest_kmh': '--lowest-kmh', 'highest_kmh': '--highest-kmh',
          'step_kmh': '--step-kmh', 'points': '--points',
          'seat_stiffness': OPTION_NAMES['seat_stiffness_n_per_m'],
          'seat_damping': OPTION_NAMES['seat_damping_n_s_per_m'],
          'seat_x': OPTION_NAMES['seat_x_m'],
          'height_m': '--obstacle-height-m', 'rms_elevation_m': '--rms-elevation-m',
          'criterion': '--criterion', 'cutoff_hz': '--lowpass-hz', 'order': '--lowpass-order'}
OBSTACLE_ONLY = (('lowpass_hz', '--lowpass-hz'), ('lowpass_order', '--lowpass-order'),
                 ('lowpass', '--lowpass'))


def register(sub: Subparsers) -> None:
    from afv_mobility.ride_limits.random_road import DEFAULT_ROAD_CLASS
    parser = sub.add_parser(
        'ride-limit', help="ride-limiting speed: NRMM's 6 W absorbed power on random terrain, "
                           '2.5 g peak over a half-round obstacle',
        description='The speed at which a ride criterion reaches its limit. Random terrain '
                    '(--road-class A-H at the class geometric mean, or --rms-elevation-m over '
                    'the ISO 8608 band 0.011-2.83 cycles/m): absorbed power (default 6 W) or '
                    'ISO 2631-1 Wk-weighted r.m.s. a_w, in the frequency domain. Half-round '
                    'obstacle (--obstacle-height-m): peak seat acceleration low-passed at 30 Hz '
                    '(default 2.5 g), by time-domain runs. The speed grid is scanned, then '
                    'the first crossing bisected to 0.1 km/h; the criterion need not grow '
                    'with speed.')
    add_options(parser, ModelSettings)      # --preset, --input-mode, --seat-*: as simulate
    terrain = parser.add_mutually_exclusive_group()
    terrain.add_argument('--road-class', metavar='A-H',
                         help=f'ISO 8608 road class (default {DEFAULT_ROAD_CLASS})')
    terrain.add_argument('--rms-elevation-m', type=float, metavar='R',
                         help='road r.m.s. elevation over the ISO 8608 band (m; w = 2)')
    terrain.add_argument('--obstacle-height-m', type=float, metavar='H',
                         help='half-round obstacle of height (= radius) H (m)')
    parser.add_argument('--criterion', metavar='NAME[:LIMIT]',
                        help='absorbed-power[:W] (default on random terrain, 6 W), aw[:m/s2] '
                             '(default 0.8), peak-g[:g] (obstacle, default 2.5 g)')
    # The scan's defaults are SpeedScan's own (one source).
    from afv_mobility.ride_limits import SpeedScan
    parser.add_argument('--lowest-kmh', type=float, default=SpeedScan.lowest_kmh,
                        help='lowest speed (km/h)')
    parser.add_argument('--highest-kmh', type=float, default=SpeedScan.highest_kmh,
                        help='highest speed of the scan (km/h)')
    parser.add_argument('--step-kmh', type=float, default=SpeedScan.step_kmh,
                        help='scan step (km/h)')
    parser.add_argument('--points', type=int,
                        help='random terrain: spatial frequencies of the integration grid '
                             '(default 2000)')
    parser.add_argument('--lowpass-hz', type=float,
                        help='obstacle: Butterworth low-pass before the peak (Hz, default 30; '
                             '0: none)')
    parser.add_argument('--lowpass-order', type=int, help='obstacle: filter order (default 4)')
    parser.add_argument('--lowpass', choices=('zero-phase', 'causal'),
                        help='obstacle: zero-phase forward-backward filtering (default) or the '
                             'causal filter')
    parser.add_argument('--png', help='save the criterion vs speed, with the limit, to this PNG')
    add_json_flag(parser)
    parser.set_defaults(func=run)


def build_case(args: argparse.Namespace) -> RandomRoadCase | ObstacleCase:
    """The case the options describe, validated (errors name the options)."""
    from afv_mobility.ride_limits import (
        ObstacleCase,
        PeakFilter,
        RandomRoad,
        RandomRoadCase,
        SpeedScan,
        VehicleSpec,
        parse_criterion,
    )
    from afv_mobility.ride_limits.random_road import DEFAULT_POINTS

    from afv_terrain.profiles.iso8608 import ROAD_CLASSES

    model = settings_from_args(ModelSettings, args)
    vehicle = VehicleSpec(preset=model.preset, input_mode=model.input_mode,
                          seat_stiffness=model.seat_stiffness_n_per_m,
                          seat_damping=model.seat_damping_n_s_per_m, seat_x=model.seat_x_m)
    scan = SpeedScan(args.lowest_kmh, args.highest_kmh, args.step_kmh)
    if args.obstacle_height_m is not None:
        if args.points is not None:
            raise CliError('--points: applies to random terrain (--road-class, '
                           '--rms-elevation-m), not to --obstacle-height-m')
        criterion = parse_criterion(args.criterion or 'peak-g')
        given = {'cutoff_hz': args.lowpass_hz, 'order': args.lowpass_order}
        peak_filter = PeakFilter(**{k: v for k, v in given.items() if v is not None},
                                 zero_phase=args.lowpass != 'causal')
        case = ObstacleCase(vehicle=vehicle, height_m=args.obstacle_height_m,
                            criterion=criterion, scan=scan, peak_filter=peak_filter)
        return case.validate(LABELS)
    for attribute, option in OBSTACLE_ONLY:
        if getattr(args, attribute) is not None:
            raise CliError(f'{option}: applies to --obstacle-height-m, not to random terrain')
    if args.rms_elevation_m is not None:
        road = RandomRoad.from_rms(args.rms_elevation_m, label='--rms-elevation-m')
    else:
        from afv_mobility.ride_limits.random_road import DEFAULT_ROAD_CLASS
        letter = str(args.road_class or DEFAULT_ROAD_CLASS).strip().upper()
        if letter not in ROAD_CLASSES:
            raise CliError(f'--road-class: expected an ISO 8608 class, one of '
                           f'{" ".join(ROAD_CLASSES)}, got {args.road_class!r}')
        road = RandomRoad.from_class(letter)
    criterion = parse_criterion(args.criterion or 'absorbed-power')
    case = RandomRoadCase(vehicle=vehicle, road=road, criterion=criterion, scan=scan,
                          points=DEFAULT_POINTS if args.points is None else args.points)
    return case.validate(LABELS)


def run(args: argparse.Namespace) -> int:
    from afv_mobility.ride_limits import ride_limit

    case = build_case(args)
    check_output_file(args.png, '--png')
    result = ride_limit(case)
    payload = result.to_dict()
    payload['scan'].update(result.details)
    payload.update(case=case.describe(), png=args.png)
    if args.png:
        plot(args.png, payload, title(payload))
    if args.json:
        emit_json(payload)
        return 0
    print_text(payload)
    return 0


def terrain_text(case: dict[str, Any]) -> str:
    if case['terrain'] == 'obstacle':
        return (f"half-round obstacle {case['height_m']:g} m ({case['height_in']:.3g} in) "
                f"high, peak low-passed: {filter_text(case['filter'])}")
    rms = (f"r.m.s. {case['rms_elevation_m'] * 1e3:.4g} mm ({case['rms_elevation_in']:.3g} in) "
           f"over {case['band_cycles_per_m'][0]:g}-{case['band_cycles_per_m'][1]:g} cycles/m")
    name = (f"ISO 8608 class {case['road_class']}" if case['road_class']
            else 'ISO 8608 road (w = 2)')
    return f"{name}, Gd(n0) = {case['displacement_psd_n0_m3']:.4g} m³, {rms}"


def filter_text(spec: dict[str, Any]) -> str:
    if spec['kind'] == 'none':
        return 'no filter'
    return f"Butterworth order {spec['order']} at {spec['cutoff_hz']:g} Hz, {spec['phase']}"


def title(payload: dict[str, Any]) -> str:
    case = payload['case']
    return (f"{terrain_text(case).split(',')[0]}, preset {case['vehicle']['preset']}, "
            f"{payload['criterion']['text']}")


def print_text(payload: dict[str, Any]) -> None:
    case, criterion = payload['case'], payload['criterion']
    unit = criterion['unit']
    print(f"terrain: {terrain_text(case)}")
    vehicle = case['vehicle']
    print(f"vehicle: preset {vehicle['preset']}, input mode {vehicle['input_mode']}, seat "
          f"Kp {vehicle['seat_stiffness']:g} N/m, Cp {vehicle['seat_damping']:g} N s/m, "
          f"Xp {vehicle['seat_x']:g} m; {case['method']}")
    scan = payload['scan']
    limit = criterion['limit']
    if case['terrain'] == 'obstacle':
        header = ['speed km/h', f'peak {unit}', 'low-passed m/s²', 'unfiltered m/s²', 'limit']
        columns = [scan['value'], scan['lowpass_peak_m_s2'], scan['peak_m_s2']]
        formats = ['{:.3f}', '{:.3f}', '{:.3f}']
    else:
        header = ['speed km/h', 'absorbed power W', 'a_w m/s²', 'r.m.s. m/s²', 'limit']
        columns = [scan['absorbed_power_w'], scan['weighted_rms_m_s2'], scan['rms_m_s2']]
        formats = ['{:.4g}', '{:.4g}', '{:.4g}']
    rows = []
    for i, speed in enumerate(scan['speed_kmh']):
        mark = f'>= {limit:g} {unit}' if scan['value'][i] >= limit else ''
        cells = [fmt.format(col[i]) for fmt, col in zip(formats, columns, strict=True)]
        rows.append([f'{speed:g}', *cells, mark])
    print_table(rows, header)
    if payload['reached']:
        low, high = payload['bracket_kmh']
        print(f"ride-limiting speed: {payload['ride_limiting_speed_kmh']:.1f} km/h "
              f"({criterion['text']}: {payload['value_at_limit']:.4g} {unit} there; crossing "
              f"between {low:.2f} and {high:.2f} km/h)")
    else:
        print(f"ride-limiting speed: not found ({criterion['text']}): {payload['reason']}")
    if payload['png']:
        print(f"plot: {payload['png']}")


def plot(path: str, payload: dict[str, Any], heading: str) -> None:
    """PNG: the criterion at every speed tried, the limit line and the limiting speed."""
    from matplotlib.figure import Figure

    criterion, scan, refinement = payload['criterion'], payload['scan'], payload['refinement']
    fig = Figure(figsize=(8, 4.8))
    ax = fig.subplots()
    ax.plot(scan['speed_kmh'], scan['value'], 'o-', lw=1.2, label='scan')
    if refinement['speed_kmh']:
        ax.plot(refinement['speed_kmh'], refinement['value'], 'x', color='tab:orange',
                label='bisection')
    ax.axhline(criterion['limit'], color='tab:red', lw=1.0, ls='--',
               label=f"limit {criterion['limit']:g} {criterion['unit']}")
    if payload['reached']:
        speed = payload['ride_limiting_speed_kmh']
        ax.axvline(speed, color='tab:green', lw=1.0,
                   label=f'ride-limiting speed {speed:.1f} km/h')
    else:
        ax.text(0.02, 0.95, 'limit not reached in the scan' if payload['outcome'] ==
                'not_reached' else 'already above the limit at the lowest speed',
                transform=ax.transAxes, va='top')
    ax.set_xlabel('speed (km/h)')
    ax.set_ylabel(f"{criterion['quantity']} ({criterion['unit']})")
    ax.set_title(heading, fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=8)
    fig.tight_layout()
    with user_path(path, 'write the plot'):
        fig.savefig(path, dpi=110)
