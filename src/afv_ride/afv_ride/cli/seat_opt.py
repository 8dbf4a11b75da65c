"""``afv-ride seat-opt``: seat-suspension optimisation (Invariant Points methods 1 and 2,
ISO 2631-1 comfort optimisation on the 14-dof model).

Every result carries the before/after comparison of the paper's Figs 8(a) and 9: the road,
speed, model preset, the peak, r.m.s. and Wk-weighted r.m.s. of the seat acceleration for
the nominal and the optimised parameters, and the improvement in percent; ``--png FILE``
plots the two (three for method 2: nominal, the paper's GA point, the minimiser).

For the invariant methods the 2-dof model of Fig. 2 needs a base motion (``--base``):
'track' (default) applies the road profile directly to the seat spring, as the paper did
(ERRATA 11), so the seat sees the full 0.15 m track swing; 'floor' drives it with the chassis
floor under the seat computed by the 14-dof model of ``--preset`` on the same road and speed
(the physically meaningful base: the chassis suspension and track pads filter the road
first). The comfort method always runs the 14-dof model and takes no ``--base``.

The JSON headline ``Ks``, ``Cs`` (N/m, N s/m) depend on the method: for the invariant methods
they are the 2-dof Ks, Cs of the paper, i.e. the thigh/pelvis-to-seat *cushion* (ERRATA 11,
also ``cushion_stiffness``/``cushion_damping``); for comfort they are the optimised *seat
suspension* Kp, Cp (also ``seat_stiffness``/``seat_damping`` and ``Kp``/``Cp``), the
cushion being ``cushion_stiffness``/``cushion_damping``.

Comfort keeps the seat usable under gravity: ``--static-sag-limit`` (m, default 0.075, an
engineering default for a mechanical suspension seat, not a standard; 0 disables) bounds the
static sag (m_occupant + m_seat) g / Kp of the seat suspension, imposed as the lower bound
Kp >= (m_occupant + m_seat) g / limit; ``--travel-limit`` bounds the dynamic seat-to-floor
stroke. The cushion sag m_occupant g / Kth is reported, not limited.
"""
from __future__ import annotations

import argparse

from afv_ride.cli.common import add_json_flag, add_preset_option, emit_json, print_table

METHODS = ('invariant-closed-form', 'invariant-ga', 'comfort')
#: Default of --static-sag-limit (m); the same as afv_seat_opt.comfort_opt's, kept literal so
#: that ``--help`` needs no import of the optimiser.
DEFAULT_STATIC_SAG_LIMIT = 0.075


def _pair(text: str) -> list[float]:
    parts = text.split(',')
    if len(parts) != 2:
        raise ValueError(f'expected LOW,HIGH, got {text!r}')
    return [float(p) for p in parts]


def register(sub) -> None:
    p = sub.add_parser(
        'seat-opt', help='optimise the seat suspension (paper methods 1 and 2, comfort)',
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description=(
            'invariant-closed-form: eq 17 (both damping formulas, ERRATA 1).\n'
            'invariant-ga: eqs 18-23 by pymoo GA on log10 F + least-squares polish, beside\n'
            '  the paper point (ERRATA 10).\n'
            'comfort: Kp, Cp (and Kth, Cth) minimising the Wk-weighted r.m.s. of the 14-dof\n'
            '  model under a seat-travel limit and a static-sag limit.\n\n'
            'Ks, Cs of the result (N/m, N s/m):\n'
            '  invariant methods: the 2-dof Ks, Cs of the paper = the CUSHION\n'
            '    (thigh/pelvis-to-seat, ERRATA 11), also cushion_stiffness, cushion_damping;\n'
            '  comfort: the optimised SEAT SUSPENSION Kp, Cp (= seat_stiffness, seat_damping,\n'
            '    Kp, Cp); the cushion is under cushion_stiffness, cushion_damping.'))
    p.add_argument('--method', choices=METHODS, required=True)
    p.add_argument('--ms', type=float, help='method 1: occupant mass ms (kg), default 61')
    p.add_argument('--mt', type=float, help='method 1: seat mass mt (kg), default 10')
    p.add_argument('--kt', type=float, help='method 1: seat stiffness Kt (N/m), default 90000')
    p.add_argument('--formula', choices=('corrected', 'as-printed'), default='corrected',
                   help="method 1: Cs' of eq 17 with (ms+mt)^4 ('corrected', reproduces the "
                        "paper's 806.94 N s/m, ERRATA 1) or (ms mt)^4 as printed; both are "
                        "always listed, this picks the headline Ks, Cs")
    p.add_argument('--base', choices=('track', 'floor'),
                   help="invariant methods: base of the 2-dof before/after run: 'track' "
                        "(default; the road applied directly to the seat spring, as the paper, "
                        "ERRATA 11) or 'floor' (the chassis floor under the seat from the "
                        "14-dof model of --preset on the same road and speed)")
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
    p.add_argument('--road-class', default='C', help='iso8608 road class A-H')
    p.add_argument('--road-seed', type=int, default=0,
                   help='invariant methods on iso8608: seed of the road realisation')
    p.add_argument('--duration', type=float,
                   help='invariant methods: length of the before/after run (s); default the '
                        'crossing plus 3 s (paper track) or 10 s (iso8608)')
    p.add_argument('--rate', type=float, default=1000.0,
                   help='invariant methods: sample rate of the before/after run (Hz)')
    p.add_argument('--location', choices=('seat', 'head'), default='seat')
    p.add_argument('--travel-limit', type=float, default=0.05,
                   help='comfort: limit of the dynamic seat travel |Yp - floor| (m)')
    p.add_argument('--static-sag-limit', type=float, default=DEFAULT_STATIC_SAG_LIMIT,
                   metavar='M',
                   help='comfort: limit of the static sag of the seat suspension, '
                        '(m_occupant + m_seat) g / Kp (m), imposed as Kp >= '
                        '(m_occupant + m_seat) g / M; default %(default)s, an engineering '
                        'default (typical mechanical suspension seat), not a standard; '
                        '0 disables')
    p.add_argument('--cushion', action='store_true', help='comfort: also optimise Kth, Cth')
    for name in ('seat_stiffness', 'seat_damping', 'cushion_stiffness', 'cushion_damping'):
        p.add_argument(f'--bound-{name.replace("_", "-")}', type=_pair, metavar='LOW,HIGH',
                       dest=f'bound_{name}')
    p.add_argument('--pareto', action='store_true',
                   help='comfort: also the NSGA-II front of a_w against seat travel (a table '
                        'in the text output, "pareto" in the JSON, a panel of --png)')
    p.add_argument('--png', metavar='FILE',
                   help='before/after plot of the seat acceleration, nominal vs optimised '
                        '(Figs 8(a) and 9); a PSD for comfort on iso8608. With --pareto the '
                        'same FILE gets a second panel below: the front, a_w vs travel, '
                        'with the nominal seat, the chosen optimum and the travel limit marked')
    add_json_flag(p)
    p.set_defaults(func=run)


def build_request(args) -> dict:
    req: dict = {'method': args.method, 'seed': args.seed}
    if args.method != 'comfort':
        req.update(base=args.base or 'track', preset=args.preset, road=args.road,
                   speed_kmh=args.speed_kmh, road_class=args.road_class,
                   road_seed=args.road_seed, rate=args.rate)
        if args.duration is not None:
            req['duration'] = args.duration
    elif args.base is not None:
        req['base'] = args.base          # refused by the core, with the reason
    if args.method == 'invariant-closed-form':
        req['formula'] = args.formula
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
                   location=args.location, travel_limit=args.travel_limit,
                   static_sag_limit=args.static_sag_limit, variables=names,
                   pareto=args.pareto,
                   bounds={k: getattr(args, f'bound_{k}') for k in names
                           if getattr(args, f'bound_{k}') is not None})
    for key in ('population', 'generations'):
        if getattr(args, key) is not None:
            req[key] = getattr(args, key)
    return req


def run(args) -> int:
    from afv_seat_opt.requests import run_request
    series: dict | None = {} if args.png else None
    result = run_request(build_request(args), series)
    if args.png:
        from afv_seat_opt.report import comfort_pareto_series, series_png
        series_png(args.png, series,
                   comfort_pareto_series(result) if result.get('pareto') else None)
        result['png'] = args.png
    if args.json:
        emit_json(result)
        return 0
    _print(result)
    return 0


def _print_before_after(result: dict, plot_line: bool = True) -> None:
    block = result['before_after']
    preset = ('preset: not used (track applied directly)' if block.get('base') == 'track'
              else f"preset: {block['preset']}")
    where = (f"{block['road']} at {block['speed_kmh']} km/h, {preset}, "
             f"{block['model']}" + (f", base {block['base']}" if block.get('base') else ''))
    print(f"before/after ({block['quantity']}, m/s^2): {where}")
    gain = block['improvement_percent']
    rows = [[label] + [f'{fig[k]:.4g}' for k in ('peak', 'rms', 'weighted_rms')]
            for label, fig in zip(block['labels'], (block['nominal'], block['optimised']))]
    rows.append(['improvement %'] + [('-' if gain[k] is None else f'{gain[k]:.1f}')
                                     for k in ('peak', 'rms', 'weighted_rms')])
    print_table(rows, ['', 'peak', 'r.m.s.', 'Wk r.m.s.'])
    if plot_line and result.get('png'):
        print(f"plot: {result['png']}")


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
        _print_before_after(result)
    elif m == 'invariant-ga':
        comp = result['comparison']
        rows = []
        for name in ('nominal', 'paper', 'minimiser'):
            r = comp[name]
            rows.append([name] + [f'{r[k]:.6g}' for k in ('ms', 'mt', 'Cs', 'Ks', 'Kt')]
                        + [f"{r['objective']:.3e}",
                           f"{r['response']['seat']['peak']:.3f}",
                           f"{r['response']['seat']['weighted_rms']:.3f}",
                           f"{r['response']['occupant']['weighted_rms']:.3f}"])
        print_table(rows, ['point', 'ms', 'mt', 'Cs', 'Ks', 'Kt', 'F', 'seat peak',
                           'seat a_w', 'occupant a_w'])
        print(f"{result['algorithm']} seed {result['seed']}: {result['n_generations']} "
              f"generations, {result['n_evaluations']} evaluations; {result['message']}")
        base = comp['base']
        print(f"accelerations in m/s^2 on {base['road']} at {base['speed_kmh']:g} km/h, base "
              f"{base['base']} ({base['description']}); F of eqs 18-22 (ERRATA 10)")
        _print_before_after(result)
    else:
        _print_comfort(result)


#: Relative slack of the limits, the same as the core's ``feasible`` flag.
_LIMIT_SLACK = 1e-9


def _violations(result: dict) -> list[str]:
    """The limits the comfort optimum breaks, each with by how much."""
    out = []
    travel, limit = result['figures']['travel'], result['travel_limit_m']
    if travel > limit * (1 + _LIMIT_SLACK):
        out.append(f"seat travel {travel:.4g} m > travel limit {limit:.4g} m, by "
                   f"{travel - limit:.4g} m (+{100 * (travel - limit) / limit:.0f} %)")
    sag, sag_limit = result['static_sag_m']['seat_suspension'], result['static_sag_limit_m']
    if sag_limit and sag > sag_limit * (1 + _LIMIT_SLACK):
        out.append(f"static sag {sag:.4g} m > static sag limit {sag_limit:.4g} m, by "
                   f"{sag - sag_limit:.4g} m (+{100 * (sag - sag_limit) / sag_limit:.0f} %)")
    return out


def _on_bounds(result: dict) -> str:
    """'Kp on the upper bound 200000 N/m (user), ...' or 'none'."""
    from afv_seat_opt.comfort_opt import SYMBOLS
    named = []
    for name, where in result['active_bounds'].items():
        if not where:
            continue
        side, source = where.split(' ', 1)
        value = result['bounds'][name][0 if side == 'lower' else 1]
        unit = 'N/m' if name.endswith('stiffness') else 'N s/m'
        named.append(f"{SYMBOLS[name]} = {result[name]:.6g} on the {side} bound "
                     f"{value:.6g} {unit} {source}")
    return ', '.join(named) or 'none'


def _print_comfort(result: dict) -> None:
    from afv_seat_opt.comfort_opt import SYMBOLS
    speed = (f"{result['speed_kmh']:g} km/h" if 'speed_kmh' in result and
             not isinstance(result['speed_kmh'], list) else
             f"{', '.join(f'{v:g}' for v in result['speeds_kmh'])} km/h")
    sag_limit = result['static_sag_limit_m']
    print(f"comfort: minimise a_w of {result['location']}, {result['road']} at {speed}, "
          f"preset {result['preset']}; travel limit {result['travel_limit_m']:g} m "
          f"({result['travel']}), static sag limit "
          + (f"{sag_limit:g} m" if sag_limit else 'off'))
    broken = _violations(result)
    if not result['feasible']:
        nominal = result['nominal']
        print('WARNING: no feasible seat within the bounds: the search found none; the '
              'optimum below is the least-violating seat found and breaks a limit: '
              + ('; '.join(broken) if broken else "see 'feasible' in --json")
              + ('' if nominal['feasible'] else
                 f"; the nominal seat is infeasible too (travel "
                 f"{nominal['figures']['travel']:.4g} m)")
              + '. Relax --travel-limit/--static-sag-limit or widen the bounds.')
    nom = result['nominal']
    rows = [['nominal', f"{nom['seat_stiffness']:.0f}", f"{nom['seat_damping']:.0f}",
             f"{nom['figures']['weighted_rms']:.4f}", f"{nom['figures']['travel']:.4f}",
             f"{nom['static_sag_m']['seat_suspension']:.4f}"],
            ['optimum' + ('' if result['feasible'] else ' (INFEASIBLE)'),
             f"{result['Kp']:.0f}", f"{result['Cp']:.0f}",
             f"{result['objective']:.4f}", f"{result['figures']['travel']:.4f}",
             f"{result['static_sag_m']['seat_suspension']:.4f}"]]
    print_table(rows, ['seat suspension', 'Ks = Kp N/m', 'Cs = Cp N s/m', 'a_w m/s^2',
                       'travel m', 'static sag m'])
    info = result['bounds_info']
    kp_low = info['seat_stiffness_lower_bound']
    if kp_low is not None:
        derived = info['static_sag_min_seat_stiffness']
        print(f"Kp lower bound in force: {kp_low}"
              + (f" (Kp >= {derived:.0f} N/m from the static sag limit)" if derived else ''))
    print(f"optimum on a bound (within {100 * result['active_bounds_tolerance']:g} % of the "
          f"log10 width of the box): {_on_bounds(result)}")
    print(f"cushion Kth {result['cushion_stiffness']:.0f} N/m, Cth "
          f"{result['cushion_damping']:.0f} N s/m, static sag "
          f"{result['static_sag_m']['cushion']:.4f} m (not limited)")
    print(f"improvement over the nominal seat: {result['improvement_percent']:.1f} %"
          + ('' if result['feasible'] else ' (INFEASIBLE optimum, see the WARNING)'))
    _print_before_after(result, plot_line=False)
    if result.get('pareto'):
        variables = result['variables']
        print(f"Pareto front (NSGA-II, a_w against travel, sorted by travel, "
              f"{len(result['pareto'])} points):")
        rows = [[str(n)] + [f'{p[v]:.0f}' for v in variables]
                + [f"{p['weighted_rms']:.4f}", f"{p['travel']:.4f}",
                   'yes' if p['travel'] <= result['travel_limit_m'] else 'no']
                for n, p in enumerate(result['pareto'], 1)]
        units = {v: 'N/m' if v.endswith('stiffness') else 'N s/m' for v in variables}
        print_table(rows, ['#'] + [f'{SYMBOLS[v]} {units[v]}' for v in variables]
                    + ['a_w m/s^2', 'travel m', 'within travel limit'])
    if result.get('png'):
        print(f"plot: {result['png']}"
              + (' (before/after above, Pareto front below)' if result.get('pareto') else ''))
