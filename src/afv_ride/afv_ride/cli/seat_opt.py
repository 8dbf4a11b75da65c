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

On a terminal (stdout and stderr both TTYs, no ``--json``) a progress bar on stderr shows
the evaluations, the stage, the generations and the best objective so far.
"""
from __future__ import annotations

import argparse
import inspect
import math
import sys
import time
from typing import Any

from afv_interfaces.specs import add_options, from_options
from afv_ride.cli.common import add_json_flag, emit_json, print_table
from afv_seat_opt.settings import REQUEST_TYPES

DESCRIPTION = (
    'invariant-closed-form: eq 17 (both damping formulas, ERRATA 1).\n'
    'invariant-ga: eqs 18-23 by pymoo GA on log10 F + least-squares polish, beside\n'
    '  the paper point (ERRATA 10).\n'
    'comfort: Kp, Cp (and Kth, Cth) minimising the Wk-weighted r.m.s. of the 14-dof\n'
    '  model under a seat-travel limit and a static-sag limit.\n\n'
    'Ks, Cs of the result (N/m, N s/m):\n'
    '  invariant methods: the 2-dof Ks, Cs of the paper = the CUSHION\n'
    '    (thigh/pelvis-to-seat, ERRATA 11), also cushion_stiffness, cushion_damping;\n'
    '  comfort: the optimised SEAT SUSPENSION Kp, Cp (= seat_stiffness, seat_damping,\n'
    '    Kp, Cp); the cushion is under cushion_stiffness, cushion_damping.\n\n'
    "Run 'afv-ride seat-opt METHOD --help' for the options of one method.")

PNG_HELP = {
    'comfort': 'before/after plot of the seat (or head) acceleration, nominal vs optimised '
               '(Figs 8(a) and 9); a PSD on iso8608. With --pareto the same FILE gets a '
               'second panel below: the front, a_w vs travel, with the nominal seat, the '
               'chosen optimum and the travel limit marked',
}
PNG_DEFAULT_HELP = ('before/after plot of the 2-dof seat acceleration, nominal vs optimised '
                    '(Figs 8(a) and 9)')


def register(sub) -> None:
    p = sub.add_parser(
        'seat-opt', help='optimise the seat suspension (paper methods 1 and 2, comfort)',
        formatter_class=argparse.RawDescriptionHelpFormatter, description=DESCRIPTION)
    methods = p.add_subparsers(dest='method', metavar='METHOD', title='methods')
    methods.required = True
    for method, cls in REQUEST_TYPES.items():
        m = methods.add_parser(method, help=cls.summary,
                               description=inspect.cleandoc(cls.__doc__ or ''),
                               formatter_class=argparse.RawDescriptionHelpFormatter)
        add_options(m, cls)
        m.add_argument('--png', metavar='FILE', help=PNG_HELP.get(method, PNG_DEFAULT_HELP))
        add_json_flag(m)
        m.set_defaults(func=run, request_type=cls)


def progress_bar_wanted(args, stdout=None, stderr=None) -> bool:
    """A progress bar only for a person at a terminal: stdout and stderr TTYs, no --json."""
    streams = (sys.stdout if stdout is None else stdout, sys.stderr if stderr is None else stderr)
    return not args.json and all(getattr(s, 'isatty', lambda: False)() for s in streams)


class ProgressBar:
    """A tqdm bar on ``stream``, fed the optimiser's progress (redrawn at most every
    ``interval_s`` of ``clock``, and at the end).
    """

    def __init__(self, method: str, stream, interval_s: float = 0.1, clock=time.monotonic):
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


def run(args) -> int:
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


def _print_before_after(result: dict, plot_line: bool = True) -> None:
    block = result['before_after']
    preset = ('preset: not used (track applied directly)' if block.get('base') == 'track'
              else f"preset: {block['preset']}")
    where = (f"{block['road']} at {block['speed_kmh']} km/h, {preset}, "
             f"{block['model']}" + (f", base {block['base']}" if block.get('base') else ''))
    print(f"before/after ({block['quantity']}, m/s^2): {where}")
    gain = block['improvement_percent']
    rows = [[label] + [f'{fig[k]:.4g}' for k in ('peak', 'rms', 'weighted_rms')]
            for label, fig in zip(block['labels'], (block['nominal'], block['optimised']),
                                  strict=True)]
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
              + '. Relax --travel-limit-m/--static-sag-limit-m or widen the bounds.')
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
