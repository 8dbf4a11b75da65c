"""`afv-ride compare A B`: compare two seat-acceleration signals (bags or text files).

A is compared with B: ``lag_s`` is the delay of A behind B (> 0: A lags B) and
``weighted_rms_ratio`` is a_w(A) / a_w(B). Defaults: the bag's only Imu topic, else
/daq/seat/imu or /dynamics/seat/imu, whichever is present.
"""
from __future__ import annotations

import argparse
import math

from afv_ride.cli.common import add_json_flag, emit_json, print_table

DEFAULT_MAX_LAG_S = 0.5  # keep equal to afv_ride.compare.DEFAULT_MAX_LAG_S (not imported: fast --help)


def register(sub) -> None:
    parser = sub.add_parser(
        'compare', help='compare two seat-acceleration signals (simulation vs DAQ, run vs run)',
        description='Compare A with B (bags: sensor_msgs/Imu linear_acceleration.z with header '
                    'stamps; or text files: CSV time,accel or the ASCII recording format). '
                    'Aligns by stamps, then by the cross-correlation lag, resamples both to a '
                    'common rate over the overlap and prints r.m.s., peak, crest factor, ISO '
                    '2631-1 Wk a_w, VDV, MTVV, correlation, difference r.m.s. and a_w ratio A/B.')
    parser.add_argument('a', metavar='A', help='bag or text file (the signal under test)')
    parser.add_argument('b', metavar='B', help='bag or text file (the reference)')
    parser.add_argument('--topic-a', metavar='T', help="Imu topic in A (default: auto)")
    parser.add_argument('--topic-b', metavar='T', help="Imu topic in B (default: auto)")
    parser.add_argument('--no-align', action='store_true',
                        help='do not estimate or apply a cross-correlation lag (stamps only)')
    parser.add_argument('--max-lag', type=float, default=DEFAULT_MAX_LAG_S, metavar='S',
                        help=f'largest |lag| searched, s (default {DEFAULT_MAX_LAG_S})')
    parser.add_argument('--rate', type=float, metavar='HZ',
                        help='common sample rate (default: the lower of the two rates)')
    parser.add_argument('--text-rate', type=float, metavar='HZ',
                        help='sample rate of one-column text files whose header gives none')
    parser.add_argument('--stamps', choices=('auto', 'absolute', 'start'), default='auto',
                        help="'absolute': stamps as recorded; 'start': line up the first samples; "
                             "'auto' (default): absolute if the time ranges overlap, else start")
    parser.add_argument('--highpass-b', type=float, metavar='HZ',
                        help="pass B through a causal Butterworth high-pass first: the roll-off "
                             "of A's piezo sensor (its phase lead otherwise biases the lag)")
    parser.add_argument('--highpass-order', type=int, default=1, metavar='N',
                        help='order of --highpass-b (default 1)')
    parser.add_argument('--weighting', default='Wk', help='ISO 2631-1 weighting (default Wk)')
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
    lag = (f'{result.lag_s * 1e3:+.3f} ms (A behind B; peak correlation '
           f'{_number(result.lag_correlation, 3)})' if result.aligned else 'not estimated')
    print(f'stamps: {result.stamp_alignment} (A offset {result.stamp_offset_s:+.6g} s); lag: {lag}'
          + ('  WARNING: at the --max-lag limit' if result.lag_at_search_limit else ''))
    if result.highpass_b_hz is not None:
        print(f'B passed through a causal Butterworth high-pass, order {result.highpass_b_order}, '
              f'{result.highpass_b_hz:g} Hz')
    print(f'common grid: {result.sample_count} samples at {result.rate_hz:g} Hz, '
          f'{result.start_s:.4f}..{result.end_s:.4f} s\n')
    names = [('r.m.s. (m/s^2)', 'rms'), ('peak (m/s^2)', 'peak'), ('crest factor', 'crest_factor'),
             (f'{result.weighting} a_w (m/s^2)', 'weighted_rms'),
             (f'{result.weighting} peak (m/s^2)', 'weighted_peak'),
             (f'{result.weighting} crest factor', 'weighted_crest_factor'),
             ('VDV (m/s^1.75)', 'vdv'), ('MTVV (m/s^2)', 'mtvv')]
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
    from afv_ride.compare import compare_sources, save_comparison_png

    result = compare_sources(args.a, args.b, topic_a=args.topic_a, topic_b=args.topic_b,
                             text_rate_hz=args.text_rate, align=not args.no_align,
                             max_lag_s=args.max_lag, rate_hz=args.rate, stamps=args.stamps,
                             weighting=args.weighting, highpass_b_hz=args.highpass_b,
                             highpass_b_order=args.highpass_order)
    if args.png:
        save_comparison_png(result, args.png)
    if args.json:
        payload = result.to_dict()
        if args.png:
            payload['png'] = str(args.png)
        emit_json(payload)
    else:
        _print_text(result)
        if args.png:
            print(f'\nwrote {args.png}')
    return 0
