"""``afv-ride seat-opt``: seat-suspension optimisation (Invariant Points methods 1 and 2,
ISO 2631-1 comfort optimisation on the 14-dof model)."""
from __future__ import annotations

import json

from afv_ride.cli.common import add_json_flag, add_preset_option, emit_json, print_table

METHODS = ('invariant-closed-form', 'invariant-ga', 'comfort')


def _pair(text: str) -> list[float]:
    parts = text.split(',')
    if len(parts) != 2:
        raise ValueError(f'expected LOW,HIGH, got {text!r}')
    return [float(p) for p in parts]


def register(sub) -> None:
    p = sub.add_parser(
        'seat-opt', help='optimise the seat suspension (paper methods 1 and 2, comfort)',
        description='invariant-closed-form: eq 17 (both damping formulas, ERRATA 1). '
                    'invariant-ga: eqs 18-23 by pymoo GA on log10 F + least-squares polish, '
                    'beside the paper point (ERRATA 10). comfort: Kp, Cp (and Kth, Cth) '
                    'minimising the Wk-weighted r.m.s. of the 14-dof model under a '
                    'seat-travel limit.')
    p.add_argument('--method', choices=METHODS, required=True)
    p.add_argument('--ms', type=float, help='method 1: occupant mass ms (kg), default 61')
    p.add_argument('--mt', type=float, help='method 1: seat mass mt (kg), default 10')
    p.add_argument('--kt', type=float, help='method 1: seat stiffness Kt (N/m), default 90000')
    for name in ('ms', 'mt', 'Cs', 'Ks', 'Kt'):
        p.add_argument(f'--bound-{name.lower()}', type=_pair, metavar='LOW,HIGH',
                       dest=f'bound_{name}', help=f'method 2: bounds of {name} (eq 23 default)')
    p.add_argument('--weights', type=lambda s: [float(v) for v in s.split(',')],
                   metavar='b1,b2,b3,b4', help='method 2 weights (default 1,1,1,1)')
    p.add_argument('--algorithm', choices=('ga', 'de'), default='ga')
    p.add_argument('--population', type=int)
    p.add_argument('--generations', type=int)
    p.add_argument('--restarts', type=int, default=1)
    p.add_argument('--seed', type=int, default=1)
    add_preset_option(p)
    p.add_argument('--road', choices=('paper-track', 'iso8608'), default='paper-track')
    p.add_argument('--speed-kmh', type=float, default=40.0)
    p.add_argument('--speeds-kmh', type=lambda s: [float(v) for v in s.split(',')],
                   default=[20.0, 30.0, 40.0, 50.0], help='iso8608 speed range')
    p.add_argument('--road-class', default='C')
    p.add_argument('--location', choices=('seat', 'head'), default='seat')
    p.add_argument('--travel-limit', type=float, default=0.05, help='seat travel limit (m)')
    p.add_argument('--cushion', action='store_true', help='comfort: also optimise Kth, Cth')
    for name in ('seat_stiffness', 'seat_damping', 'cushion_stiffness', 'cushion_damping'):
        p.add_argument(f'--bound-{name.replace("_", "-")}', type=_pair, metavar='LOW,HIGH',
                       dest=f'bound_{name}')
    p.add_argument('--pareto', action='store_true', help='comfort: NSGA-II front too')
    p.add_argument('--png', metavar='FILE', help='before/after seat acceleration plot')
    add_json_flag(p)
    p.set_defaults(func=run)


def build_request(args) -> dict:
    req: dict = {'method': args.method, 'seed': args.seed}
    if args.method == 'invariant-closed-form':
        for key, attr in (('ms', 'ms'), ('mt', 'mt'), ('Kt', 'kt')):
            if getattr(args, attr) is not None:
                req[key] = getattr(args, attr)
    elif args.method == 'invariant-ga':
        bounds = {k: getattr(args, f'bound_{k}') for k in ('ms', 'mt', 'Cs', 'Ks', 'Kt')
                  if getattr(args, f'bound_{k}') is not None}
        req.update(bounds=bounds, algorithm=args.algorithm, restarts=args.restarts)
        if args.weights is not None:
            req['weights'] = args.weights
    else:
        names = ['seat_stiffness', 'seat_damping'] + (
            ['cushion_stiffness', 'cushion_damping'] if args.cushion else [])
        req.update(preset=args.preset, road=args.road, speed_kmh=args.speed_kmh,
                   speeds_kmh=args.speeds_kmh, road_class=args.road_class,
                   location=args.location, travel_limit=args.travel_limit, variables=names,
                   pareto=args.pareto,
                   bounds={k: getattr(args, f'bound_{k}') for k in names
                           if getattr(args, f'bound_{k}') is not None})
    for key in ('population', 'generations'):
        if getattr(args, key) is not None:
            req[key] = getattr(args, key)
    return req


def run(args) -> int:
    from afv_seat_opt.requests import run_request
    result = run_request(build_request(args))
    if args.png:
        _plot(result, args.png)
        result['png'] = args.png
    if args.json:
        emit_json(result)
        return 0
    _print(result)
    return 0


def _plot(result: dict, path: str) -> None:
    from afv_seat_opt.report import before_after_png
    if result['method'] == 'comfort':
        from afv_seat_opt.comfort_opt import ComfortProblem
        problem = ComfortProblem(preset=result['preset'], speed_kmh=result.get('speed_kmh', 40.0))
        nominal = problem.time_response(problem.nominal())
        best = problem.time_response({k: result[k] for k in (
            'seat_stiffness', 'seat_damping', 'cushion_stiffness', 'cushion_damping')})
        before_after_png(path, nominal['t'], {
            'nominal seat (Fig. 8a)': nominal['seat.acceleration'],
            'comfort optimum (Fig. 9)': best['seat.acceleration']},
            f"14-dof seat acceleration, paper track {problem.speed_kmh:g} km/h, {problem.preset}")
        return
    from afv_seat_opt.invariant_points import PAPER_METHOD2_POINT
    from afv_seat_opt.two_dof import PAPER_NOMINAL, SeatModel2Dof, paper_track_response
    points = {'nominal (Fig. 8a)': PAPER_NOMINAL}
    if result['method'] == 'invariant-ga':
        points['paper GA point (Fig. 9)'] = PAPER_METHOD2_POINT
        points['minimiser of F'] = {k: result[k] for k in ('ms', 'mt', 'Cs', 'Ks', 'Kt')}
    else:
        points['method 1'] = {**PAPER_NOMINAL, 'Ks': result['Ks'], 'Cs': result['Cs']}
    series, t = {}, None
    for label, pt in points.items():
        r = paper_track_response(SeatModel2Dof.from_symbols(
            pt['ms'], pt['mt'], pt['Cs'], pt['Ks'], pt['Kt']))
        t, series[label] = r['t'], r['seat.acceleration']
    before_after_png(path, t, series, '2-dof seat (mt) acceleration, paper track 40 km/h '
                                      'applied directly (ERRATA 11)')


def _print(result: dict) -> None:
    m = result['method']
    if m == 'invariant-closed-form':
        print(f"method 1 (eq 17), ms={result['ms']:g} kg, mt={result['mt']:g} kg, "
              f"Kt={result['Kt']:g} N/m")
        rows = [[k, f"{v['Ks']:.2f}", f"{v['Cs']:.2f}"] for k, v in result['formulas'].items()]
        rows.append(['paper 4.4.1', f"{result['paper_reported']['Ks']:.2f}",
                     f"{result['paper_reported']['Cs']:.2f}"])
        print_table(rows, ['formula', "Ks' N/m", "Cs' N s/m"])
        print(result['note'])
    elif m == 'invariant-ga':
        comp = result['comparison']
        rows = []
        for name in ('nominal', 'paper', 'minimiser'):
            r = comp[name]
            rows.append([name] + [f'{r[k]:.6g}' for k in ('ms', 'mt', 'Cs', 'Ks', 'Kt')]
                        + [f"{r['objective']:.3e}",
                           f"{r['track']['seat']['peak']:.3f}",
                           f"{r['track']['seat']['weighted_rms']:.3f}",
                           f"{r['track']['occupant']['weighted_rms']:.3f}"])
        print_table(rows, ['point', 'ms', 'mt', 'Cs', 'Ks', 'Kt', 'F', 'seat peak',
                           'seat a_w', 'occupant a_w'])
        print(f"{result['algorithm']} seed {result['seed']}: {result['n_generations']} "
              f"generations, {result['n_evaluations']} evaluations; {result['message']}")
        print('accelerations in m/s^2 on the paper track at 40 km/h applied to the 2-dof base '
              '(ERRATA 11); F of eqs 18-22 (ERRATA 10)')
    else:
        print(json.dumps({k: result[k] for k in ('preset', 'road', 'location', 'travel_limit_m')}))
        nom = result['nominal']
        rows = [['nominal', f"{nom['seat_stiffness']:.0f}", f"{nom['seat_damping']:.0f}",
                 f"{nom['figures']['weighted_rms']:.4f}", f"{nom['figures']['travel']:.4f}"],
                ['optimum', f"{result['Kp']:.0f}", f"{result['Cp']:.0f}",
                 f"{result['objective']:.4f}", f"{result['figures']['travel']:.4f}"]]
        print_table(rows, ['seat', 'Kp N/m', 'Cp N s/m', 'a_w m/s^2', 'travel m'])
        print(f"improvement over the nominal seat: {result['improvement_percent']:.1f} %")
