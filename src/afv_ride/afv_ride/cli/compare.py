"""`afv-ride compare A B`: compare two seat-acceleration signals (bags or text files).

A is compared with B: ``lag_s`` is the delay of A behind B (> 0: A lags B) and
``weighted_rms_ratio`` is a_w(A) / a_w(B). Defaults: the bag's only Imu topic, else
/daq/seat/imu or /dynamics/seat/imu, whichever is present.

Stamps are one clock only when the sources say so (one bag or file, or bags of one graph
run: the same ``run_id`` in their ``run_metadata``) or with ``--stamps absolute``; else the
first samples are lined up and the content aligns them (cross-correlation over every lag
the records allow). An alignment that is not sure is said so (text and JSON
``alignment_confident: false``, ``alignment_reason``); with ``--strict`` it exits 3.
"""
from __future__ import annotations

import argparse
import math
import sys

from afv_ride.cli.common import Subparsers, add_json_flag, emit_json, print_table

#: Exit status of --strict when the alignment is not confident (2: an error, nothing compared).
EXIT_NOT_CONFIDENT = 3


def register(sub: Subparsers) -> None:
    parser = sub.add_parser(
        'compare', help='compare two seat-acceleration signals (simulation vs DAQ, run vs run)',
        description='Compare A with B (bags: sensor_msgs/Imu linear_acceleration.z with header '
                    'stamps; or text files: CSV time,accel or the ASCII recording format). '
                    'Aligns by stamps where they are one clock (else by the first samples), '
                    'then by the cross-correlation lag and says how sure that is, resamples '
                    'both to a common rate over the overlap and prints r.m.s., peak, crest '
                    'factor, ISO 2631-1 Wk a_w, VDV, MTVV, correlation, difference r.m.s. and '
                    'a_w ratio A/B.',
        epilog=f'Exit status: 0 compared; 2 error (nothing compared); {EXIT_NOT_CONFIDENT} '
               'with --strict, compared but the alignment is not confident.')
    parser.add_argument('a', metavar='A', help='bag or text file (the signal under test)')
    parser.add_argument('b', metavar='B', help='bag or text file (the reference)')
    parser.add_argument('--topic-a', metavar='T', help="Imu topic in A (default: auto)")
    parser.add_argument('--topic-b', metavar='T', help="Imu topic in B (default: auto)")
    parser.add_argument('--no-align', action='store_true',
                        help='do not estimate or apply a cross-correlation lag (stamps only)')
    parser.add_argument('--max-lag-s', type=float, metavar='S',
                        help='largest |lag| searched, s (default: every lag the records allow)')
    parser.add_argument('--sample-rate-hz', type=float, metavar='HZ',
                        help='common sample rate (default: the lower of the two rates)')
    parser.add_argument('--text-rate-hz', type=float, metavar='HZ',
                        help='sample rate of one-column text files whose header gives none')
    # The defaults are compare_signals' own (one source).
    from afv_data.compare.options import (
        DEFAULT_HIGHPASS_ORDER,
        DEFAULT_WEIGHTING,
        STAMP_MODES,
    )
    parser.add_argument('--stamps', choices=STAMP_MODES, default=STAMP_MODES[0],
                        help="'absolute': stamps as recorded, one clock; 'start': line up the "
                             "first samples; 'auto' (default): absolute when the sources say "
                             "their stamps are one clock (the same bag or file, or the same "
                             "run_metadata run_id) and overlap, else start. File times (a DAQ "
                             "import's default recording start) are no common clock")
    parser.add_argument('--strict', action='store_true',
                        help=f'exit {EXIT_NOT_CONFIDENT} when the alignment is not confident '
                             '(the figures are still printed)')
    parser.add_argument('--highpass-b-hz', type=float, metavar='HZ',
                        help="pass B through a causal Butterworth high-pass first: the roll-off "
                             "of A's piezo sensor (its phase lead otherwise biases the lag)")
    parser.add_argument('--highpass-order', type=int, default=DEFAULT_HIGHPASS_ORDER,
                        metavar='N', help='order of --highpass-b-hz (default %(default)s)')
    parser.add_argument('--weighting', default=DEFAULT_WEIGHTING,
                        help='ISO 2631-1 weighting (default %(default)s)')
    parser.add_argument('--accept-partial', action='store_true',
                        help='compare a bag marked as partial (an interrupted import) anyway; '
                             'refused otherwise')
    parser.add_argument('--png', metavar='FILE',
                        help='write time histories (aligned) and PSD overlay to this PNG')
    add_json_flag(parser)
    parser.set_defaults(func=run)


def _number(value: float, digits: int = 4) -> str:
    return 'n/a' if value is None or not math.isfinite(value) else f'{value:.{digits}g}'


def _print_text(result) -> None:
    print(f'A: {result.a.source}' + (f' {result.a.topic}' if result.a.topic else '')
          + f' ({result.a.sample_count} samples at {result.a.sample_rate_hz:g} Hz)')
    print(f'B: {result.b.source}' + (f' {result.b.topic}' if result.b.topic else '')
          + f' ({result.b.sample_count} samples at {result.b.sample_rate_hz:g} Hz)')
    print(f'stamps: {result.stamp_alignment} (A offset {result.stamp_offset_s:+.6g} s): '
          f'{result.stamp_reason}')
    if result.aligned:
        low, high = result.lag_search_s
        print(f'lag: {result.lag_s * 1e3:+.3f} ms (A behind B), by cross-correlation over '
              f'lags {low:+.6g}..{high:+.6g} s')
    else:
        print('lag: not estimated (--no-align)')
    if result.alignment_confident:
        print(f'alignment: confident: {result.alignment_reason}')
    else:
        print(f'alignment: NOT CONFIDENT: {result.alignment_reason}; the lag and every joint '
              'figure below may be wrong')
    if result.highpass_b_hz is not None:
        print(f'B passed through a causal Butterworth high-pass, order {result.highpass_b_order}, '
              f'{result.highpass_b_hz:g} Hz')
    print(f'common grid: {result.sample_count} samples at {result.rate_hz:g} Hz, '
          f'{result.start_s:.4f}..{result.end_s:.4f} s\n')
    names = [('r.m.s. (m/s^2)', 'rms_m_s2'), ('peak (m/s^2)', 'peak_m_s2'),
             (f'{result.weighting} a_w (m/s^2)', 'weighted_rms_m_s2'),
             (f'{result.weighting} peak (m/s^2)', 'weighted_peak_m_s2'),
             (f'{result.weighting} crest factor', 'crest_factor'),
             ('VDV (m/s^1.75)', 'vdv_m_s1_75'), ('MTVV (m/s^2)', 'mtvv_m_s2'),
             ('absorbed power (W)', 'absorbed_power_w')]
    rows = []
    for label, key in names:
        value_a, value_b = getattr(result.figures_a, key), getattr(result.figures_b, key)
        ratio = value_a / value_b if value_b else math.nan
        rows.append([label, _number(value_a), _number(value_b), _number(ratio)])
    print_table(rows, header=['figure', 'A', 'B', 'A/B'])
    print()
    print_table([['correlation coefficient', _number(result.correlation)],
                 ['r.m.s. of A - B (m/s^2)', _number(result.difference_rms)],
                 [f'{result.weighting} a_w ratio A/B', _number(result.weighted_rms_ratio)],
                 ['least-squares gain A/B', _number(result.gain_least_squares)]],
                header=['joint figure', 'value'])


def run(args: argparse.Namespace) -> int:
    from afv_data.bags import require_complete
    from afv_data.compare import compare_sources, save_comparison_png

    partial = [mark for mark in (require_complete(source, accept_partial=args.accept_partial)
                                 for source in (args.a, args.b)) if mark and not mark.complete]
    for mark in partial:
        print(f'afv-ride compare: warning: {mark.describe()}; compared as it is '
              '(--accept-partial)', file=sys.stderr)
    result = compare_sources(args.a, args.b, topic_a=args.topic_a, topic_b=args.topic_b,
                             text_rate_hz=args.text_rate_hz, align=not args.no_align,
                             max_lag_s=args.max_lag_s, rate_hz=args.sample_rate_hz,
                             stamps=args.stamps,
                             weighting=args.weighting, highpass_b_hz=args.highpass_b_hz,
                             highpass_b_order=args.highpass_order)
    if args.png:
        save_comparison_png(result, args.png)
    if args.json:
        payload = result.to_dict()
        if partial:
            payload['partial_sources'] = [mark.describe() for mark in partial]
        if args.png:
            payload['png'] = str(args.png)
        emit_json(payload)
    else:
        _print_text(result)
        if args.png:
            print(f'\nwrote {args.png}')
    if not result.alignment_confident and (args.json or args.strict):
        print(f'afv-ride compare: {"error" if args.strict else "warning"}: alignment not '
              f'confident: {result.alignment_reason}', file=sys.stderr)
    return EXIT_NOT_CONFIDENT if args.strict and not result.alignment_confident else 0
