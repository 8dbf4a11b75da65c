"""``afv-ride seat-opt METHOD``: seat-suspension optimisation (Invariant Points methods 1 and 2,
ISO 2631-1 comfort optimisation on the 14-dof model).

The options of each method are generated from its request settings
(:mod:`afv_seat_opt.settings`: defaults, units, ranges and checks live there, and the same
classes make the optimiser node's parameters and docs/schemas/seat_opt_request.schema.json).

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

Comfort keeps the seat usable under gravity: ``--static-sag-limit-m`` (default 0.075, an
engineering default for a mechanical suspension seat, not a standard; 0 disables) bounds the
static sag (m_occupant + m_seat) g / Kp of the seat suspension, imposed as the lower bound
Kp >= (m_occupant + m_seat) g / limit; ``--travel-limit-m`` bounds the dynamic seat-to-floor
stroke. The cushion sag m_occupant g / Kth is reported, not limited.

``ride-limit`` (:mod:`afv_mobility.ride_limits.seat_design`; its settings are
:class:`~afv_mobility.ride_limits.seat_settings.RideLimitRequest`, outside the node's
``REQUEST_TYPES``, since afv_seat_opt may not import the ride-limit code): the seat
suspension Kp, Cp that maximise the ride-limiting speed on a random road (``--road-class``
or ``--rms-elevation-m``, one or the other; ``--criterion``) under the same two limits, the
travel taken at the riding speed; it reports both seats' speeds, ``reached`` flags and limit
values.

On a terminal (stdout and stderr both TTYs, no ``--json``) a progress bar on stderr shows
the evaluations, the stage, the generations and the best objective so far.
"""
from __future__ import annotations

import argparse
import inspect
import math
import sys
import time
from collections.abc import Callable
from typing import Any, TextIO

from afv_mobility.ride_limits.seat_settings import AFV_RIDE_REQUEST_TYPES, RideLimitRequest

from afv_interfaces.errors import user_path
from afv_interfaces.specs import add_options, fields, from_options
from afv_ride.cli.common import Subparsers, add_json_flag, emit_json, print_table
from afv_seat_opt.settings import REQUEST_TYPES

DESCRIPTION = (
    'invariant-closed-form: eq 17 (both damping formulas, ERRATA 1).\n'
    'invariant-ga: eqs 18-23 by pymoo GA on log10 F + least-squares polish, beside\n'
    '  the paper point (ERRATA 10).\n'
    'comfort: Kp, Cp (and Kth, Cth) minimising the Wk-weighted r.m.s. of the 14-dof\n'
    '  model under a seat-travel limit and a static-sag limit.\n'
    'ride-limit: Kp, Cp maximising the ride-limiting speed (NRMM 6 W absorbed power)\n'
    '  on an ISO 8608 random road, under the same travel and static-sag limits.\n\n'
    'Ks, Cs of the result (N/m, N s/m):\n'
    '  invariant methods: the 2-dof Ks, Cs of the paper = the CUSHION\n'
    '    (thigh/pelvis-to-seat, ERRATA 11), also cushion_stiffness, cushion_damping;\n'
    '  comfort, ride-limit: the optimised SEAT SUSPENSION Kp, Cp (= seat_stiffness,\n'
    '    seat_damping, Kp, Cp); the cushion is under cushion_stiffness, cushion_damping.\n\n'
    "Run 'afv-ride seat-opt METHOD --help' for the options of one method.")

PNG_HELP = {
    'comfort': 'before/after plot of the seat (or head) acceleration, nominal vs optimised '
               '(Figs 8(a) and 9); a PSD on iso8608. With --pareto the same FILE gets a '
               'second panel below: the front, a_w vs travel, with the nominal seat, the '
               'chosen optimum and the travel limit marked',
    'ride-limit': 'the criterion against speed for the nominal and the optimised seat, with '
                  'the limit and both ride-limiting speeds',
}
#: Options of ride-limit that name the road: one or the other (as afv-ride ride-limit).
RIDE_LIMIT_ROAD_OPTIONS = ('road_class', 'rms_elevation_m')
PNG_DEFAULT_HELP = ('before/after plot of the 2-dof seat acceleration, nominal vs optimised '
                    '(Figs 8(a) and 9)')


def register(sub: Subparsers) -> None:
    p = sub.add_parser(
        'seat-opt', help='optimise the seat suspension (paper methods 1 and 2, comfort)',
        formatter_class=argparse.RawDescriptionHelpFormatter, description=DESCRIPTION)
    methods = p.add_subparsers(dest='method', metavar='METHOD', title='methods')
    methods.required = True
    for method, cls in {**REQUEST_TYPES, **AFV_RIDE_REQUEST_TYPES}.items():
        m = methods.add_parser(method, help=cls.summary,
                               description=inspect.cleandoc(cls.__doc__ or ''),
                               formatter_class=argparse.RawDescriptionHelpFormatter)
        if method in AFV_RIDE_REQUEST_TYPES:
            add_options(m.add_mutually_exclusive_group(), cls, names=RIDE_LIMIT_ROAD_OPTIONS)
            # argparse sees a conflict only for values that are not the default object, and
            # '--road-class C' parses to the interned 'C' itself: None marks "not given"
            # (ride_limit_request then keeps the settings' own default).
            m.set_defaults(**dict.fromkeys(RIDE_LIMIT_ROAD_OPTIONS))
            add_options(m, cls, skip=RIDE_LIMIT_ROAD_OPTIONS)
        else:
            add_options(m, cls)
        m.add_argument('--png', metavar='FILE', help=PNG_HELP.get(method, PNG_DEFAULT_HELP))
        add_json_flag(m)
        m.set_defaults(func=run, request_type=cls)


def progress_bar_wanted(args: argparse.Namespace, stdout: TextIO | None = None,
                        stderr: TextIO | None = None) -> bool:
    """A progress bar only for a person at a terminal: stdout and stderr TTYs, no --json."""
    streams = (sys.stdout if stdout is None else stdout, sys.stderr if stderr is None else stderr)
    return not args.json and all(getattr(s, 'isatty', lambda: False)() for s in streams)


class ProgressBar:
    """A tqdm bar on ``stream``, fed the optimiser's progress (redrawn at most every
    ``interval_s`` of ``clock``, and at the end).
    """

    def __init__(self, method: str, stream: TextIO, interval_s: float = 0.1,
                 clock: Callable[[], float] = time.monotonic) -> None:
        from tqdm import tqdm
        self._bar = tqdm(desc=f'seat-opt {method}', unit=' evaluations', file=stream,
                         leave=False, dynamic_ncols=True)
        self._interval_s = interval_s
        self._clock = clock
        self._shown = 0
        self._last = -math.inf

    def __call__(self, progress) -> None:
        now = self._clock()
        if not progress.finished and now - self._last < self._interval_s:
            return
        self._last = now
        self._bar.update(progress.evaluations - self._shown)
        self._shown = progress.evaluations
        best = ('-' if progress.best_objective is None else f'{progress.best_objective:.6g}')
        self._bar.set_postfix_str(f'{progress.stage}, generation {progress.generations}, best '
                                  f'{progress.objective_name or "objective"} {best}',
                                  refresh=False)
        self._bar.refresh()

    def close(self) -> None:
        self._bar.close()


def run(args: argparse.Namespace) -> int:
    if args.request_type.method in AFV_RIDE_REQUEST_TYPES:
        return run_ride_limit(args)
    from afv_seat_opt.progress import Monitor
    from afv_seat_opt.requests import run_request
    request = from_options(args.request_type, args)
    series: dict[str, Any] | None = {} if args.png else None
    bar = ProgressBar(request.method, sys.stderr) if progress_bar_wanted(args) else None
    try:
        result = run_request(request, series, Monitor(bar))
    finally:
        if bar is not None:
            bar.close()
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


#: Figures of a before/after block (SignalFigures keys) and their column titles.
_BEFORE_AFTER_COLUMNS = (('peak_m_s2', 'peak'), ('rms_m_s2', 'r.m.s.'),
                         ('weighted_rms_m_s2', 'Wk r.m.s.'), ('vdv_m_s1_75', 'VDV'),
                         ('absorbed_power_w', 'abs. power W'))


def _print_before_after(result: dict, plot_line: bool = True) -> None:
    block = result['before_after']
    preset = ('preset: not used (track applied directly)' if block.get('base') == 'track'
              else f"preset: {block['preset']}")
    where = (f"{block['road']} at {block['speed_kmh']} km/h, {preset}, "
             f"{block['model']}" + (f", base {block['base']}" if block.get('base') else ''))
    print(f"before/after ({block['quantity']}, m/s^2): {where}")
    gain = block['improvement_percent']
    columns = [(key, title) for key, title in _BEFORE_AFTER_COLUMNS if key in gain]
    rows = [[label] + [f'{fig[k]:.4g}' for k, _ in columns]
            for label, fig in zip(block['labels'], (block['nominal'], block['optimised']),
                                  strict=True)]
    rows.append(['improvement %'] + [('-' if gain[k] is None else f'{gain[k]:.1f}')
                                     for k, _ in columns])
    print_table(rows, [''] + [title for _, title in columns])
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
                           f"{r['response']['seat']['peak_m_s2']:.3f}",
                           f"{r['response']['seat']['weighted_rms_m_s2']:.3f}",
                           f"{r['response']['occupant']['weighted_rms_m_s2']:.3f}"])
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
              + '. Relax --travel-limit-m/--static-sag-limit-m or widen the bounds.')
    nom = result['nominal']
    rows = [['nominal', f"{nom['seat_stiffness']:.0f}", f"{nom['seat_damping']:.0f}",
             f"{nom['figures']['weighted_rms_m_s2']:.4f}", f"{nom['figures']['travel']:.4f}",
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
                + [f"{p['weighted_rms_m_s2']:.4f}", f"{p['travel']:.4f}",
                   'yes' if p['travel'] <= result['travel_limit_m'] else 'no']
                for n, p in enumerate(result['pareto'], 1)]
        units = {v: 'N/m' if v.endswith('stiffness') else 'N s/m' for v in variables}
        print_table(rows, ['#'] + [f'{SYMBOLS[v]} {units[v]}' for v in variables]
                    + ['a_w m/s^2', 'travel m', 'within travel limit'])
    if result.get('png'):
        print(f"plot: {result['png']}"
              + (' (before/after above, Pareto front below)' if result.get('pareto') else ''))


# -- ride-limit (its core is afv_mobility.ride_limits.seat_design) ------------------------------

def ride_limit_request(args: argparse.Namespace) -> RideLimitRequest:
    """The settings of ``seat-opt ride-limit``'s options (a road option not given keeps the
    settings' default).
    """
    values = argparse.Namespace(**{name: value for name, value in vars(args).items()
                                   if not (name in RIDE_LIMIT_ROAD_OPTIONS and value is None)})
    return from_options(args.request_type, values)


def run_ride_limit(args: argparse.Namespace) -> int:
    """``seat-opt ride-limit``: errors name the options (``--criterion``, ``--highest-kmh``)."""
    from afv_mobility.ride_limits.seat_design import RideLimitSeatProblem, optimise_ride_limit

    from afv_ride.cli.run_options import check_output_file
    from afv_seat_opt.progress import Monitor
    request = ride_limit_request(args)
    labels = {f.name: f.option for f in fields(args.request_type)}
    problem = RideLimitSeatProblem(request, labels)
    check_output_file(args.png, '--png')
    bar = ProgressBar(request.method, sys.stderr) if progress_bar_wanted(args) else None
    monitor = Monitor(bar)
    try:
        result = optimise_ride_limit(problem, monitor=monitor)
        monitor.finish(result['objective'])
    finally:
        if bar is not None:
            bar.close()
    result['png'] = args.png
    if args.png:
        _plot_ride_limit(args.png, result)
    if args.json:
        emit_json(result)
        return 0
    _print_ride_limit(result)
    return 0


def _speed_text(seat: dict) -> str:
    if seat['reached']:
        return f"{seat['ride_limiting_speed_kmh']:.1f}"
    return ('> ' if seat['outcome'] == 'not_reached' else '< ') + f"{seat['riding_speed_kmh']:g}"


def _print_ride_limit(result: dict) -> None:
    from afv_ride.cli.ride_limit import terrain_text
    criterion = result['criterion']
    sag_limit = result['static_sag_limit_m']
    print(f"ride-limit: maximise the ride-limiting speed ({criterion['text']}, "
          f"{criterion['quantity']}) on {terrain_text(result['road'])}; preset "
          f"{result['preset']}; travel limit {result['travel_limit_m']:g} m ({result['travel']}), "
          'static sag limit ' + (f'{sag_limit:g} m' if sag_limit else 'off'))
    if not result['feasible']:
        c = result['constraints']
        print(f"WARNING: no feasible seat within the bounds: the optimum below breaks the "
              f"travel limit ({c['travel_m']:.4g} m > {c['travel_limit_m']:.4g} m at "
              f"{c['travel_speed_kmh']:.1f} km/h). Relax --travel-limit-m or widen the bounds.")
    unit = criterion['unit']
    rows = []
    for label, seat in (('nominal', result['nominal']), ('optimum', result['optimum'])):
        c = seat['constraints']
        rows.append([label + ('' if seat['feasible'] else ' (INFEASIBLE)'),
                     f"{seat['seat_stiffness']:.0f}", f"{seat['seat_damping']:.0f}",
                     _speed_text(seat), 'yes' if seat['reached'] else 'no',
                     f"{seat['absorbed_power_w']:.4g}", f"{c['travel_m']:.4f}",
                     f"{c['static_sag_m']:.4f}"])
    print_table(rows, ['seat suspension', 'Ks = Kp N/m', 'Cs = Cp N s/m',
                       'ride-limiting speed km/h', 'reached', 'absorbed power W', 'travel m',
                       'static sag m'])
    print(f"absorbed power, travel: at the riding speed (the ride-limiting speed; the top of "
          f"the scan, {result['scan_settings']['highest_kmh']:g} km/h, when not reached)")
    for label in ('nominal', 'optimum'):
        seat = result[label]
        if not seat['reached']:
            print(f"{label}: {seat['reason']}")
    info = result['bounds_info']
    if info['seat_stiffness_lower_bound'] is not None and info['static_sag_min_seat_stiffness']:
        print(f"Kp lower bound in force: {info['seat_stiffness_lower_bound']} (Kp >= "
              f"{info['static_sag_min_seat_stiffness']:.0f} N/m from the static sag limit)")
    print(f"optimum on a bound (within {100 * result['active_bounds_tolerance']:g} % of the "
          f"log10 width of the box): {_on_bounds(result)}")
    line = (f"ride-limiting speed ({criterion['text']} {unit}): "
            f"{_speed_text(result['nominal'])} -> {_speed_text(result['optimum'])} km/h")
    if result['improvement_kmh'] is not None:
        line += (f" ({result['improvement_kmh']:+.1f} km/h, "
                 f"{result['improvement_percent']:+.1f} %)")
    else:
        line += (' (a limit outside the scan has no speed to compare; seats that do not reach '
                 'it are ranked by their margin to it)')
    print(line)
    if result.get('png'):
        print(f"plot: {result['png']}")


def _plot_ride_limit(path: str, result: dict) -> None:
    """PNG: the criterion against speed for both seats, the limit and the limiting speeds."""
    from matplotlib.figure import Figure

    from afv_ride.cli.ride_limit import terrain_text
    criterion = result['criterion']
    fig = Figure(figsize=(8, 4.8))
    ax = fig.subplots()
    for label, colour in (('nominal', 'tab:blue'), ('optimum', 'tab:green')):
        seat = result[label]
        ax.plot(seat['scan']['speed_kmh'], seat['scan']['value'], 'o-', lw=1.2, ms=3,
                color=colour, label=f"{label}: Kp {seat['seat_stiffness']:.0f} N/m, Cp "
                                    f"{seat['seat_damping']:.0f} N s/m")
        if seat['reached']:
            ax.axvline(seat['ride_limiting_speed_kmh'], color=colour, lw=1.0, ls=':',
                       label=f"{label}: {seat['ride_limiting_speed_kmh']:.1f} km/h")
    ax.axhline(criterion['limit'], color='tab:red', lw=1.0, ls='--',
               label=f"limit {criterion['limit']:g} {criterion['unit']}")
    ax.set_xlabel('speed (km/h)')
    ax.set_ylabel(f"{criterion['quantity']} ({criterion['unit']})")
    ax.set_title(f"seat for the ride limit: {terrain_text(result['road']).split(',')[0]}, "
                 f"preset {result['preset']}", fontsize=10)
    ax.grid(True, alpha=0.3)
    # the crossings matter, not how far above the limit the fastest speeds go
    top = max(max(result[label]['scan']['value']) for label in ('nominal', 'optimum'))
    ax.set_ylim(0, min(top * 1.05, 4 * criterion['limit']))
    ax.legend(fontsize=8)
    fig.tight_layout()
    with user_path(path, 'write the plot'):
        fig.savefig(path, dpi=110)
