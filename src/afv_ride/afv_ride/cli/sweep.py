"""``afv-ride sweep CAMPAIGN.yaml``: a grid of ride cases, on Dask, resumable.

The campaign file (docs/campaigns/README.md) gives the axes (speed, road class / r.m.s.
elevation / obstacle height, preset, seat stiffness, damping and position, input mode); each
case gets its figures (Wk a_w, VDV over obstacles, absorbed power, peak) and, when the file
has a ``limits`` section, the ride-limiting speed of its vehicle and terrain. Results: one
Parquet table (a row per case) and a mobility map PNG in ``--out``. Cases already in
``--out`` are not run again (:mod:`afv_mobility.campaigns`).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from afv_ride.cli.common import CliError, Subparsers, add_json_flag, emit_json


def register(sub: Subparsers) -> None:
    parser = sub.add_parser(
        'sweep', help='run a campaign (grid of cases: figures and ride-limiting speeds) on '
                      'a local Dask cluster, a Dask scheduler or serially; resumable',
        description='Run every case of a campaign file: a grid over speed, terrain (ISO 8608 '
                    'road class, r.m.s. elevation, half-round obstacle), preset, seat '
                    'stiffness, damping and position, input mode. Writes OUT/results.parquet '
                    '(one row per case), OUT/mobility_map.png (when the campaign asks for '
                    'limits) and OUT/parts/ (one part per finished batch: an interrupted '
                    'campaign run again only runs the cases not yet there).')
    parser.add_argument('campaign', metavar='CAMPAIGN.yaml', help='the campaign file')
    parser.add_argument('--out', metavar='DIR',
                        help='results directory (default: CAMPAIGN.sweep in the current '
                             'directory)')
    where = parser.add_mutually_exclusive_group()
    where.add_argument('--serial', action='store_true', help='run the cases in this process')
    where.add_argument('--scheduler', metavar='tcp://HOST:PORT',
                       help='send the cases to this running Dask scheduler (same package '
                            'versions on its workers; plain TCP, no authentication: tunnel it)')
    parser.add_argument('--connect-timeout-s', type=float, default=10.0, metavar='S',
                        help='--scheduler: how long to try to reach it (s, default 10)')
    parser.add_argument('--workers', type=int, metavar='N',
                        help='local cluster: worker processes (default: one per core)')
    parser.add_argument('--batch-size', type=int, metavar='N',
                        help="cases per task (default: the campaign's run.batch_size, 20)")
    parser.add_argument('--png', metavar='FILE',
                        help='mobility map PNG (default OUT/mobility_map.png)')
    parser.add_argument('--no-progress', action='store_true',
                        help='no progress bar (there is none off a terminal anyway)')
    add_json_flag(parser)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from afv_mobility.campaigns import LOCAL, MAP, SERIAL, load_campaign, run_campaign
    from afv_mobility.campaigns.execute import check_scheduler
    from afv_mobility.campaigns.mobility_map import plot_mobility_map
    from afv_mobility.campaigns.summary import summarise, summary_text

    from afv_ride.cli.run_options import check_output_file

    if args.workers is not None and args.workers < 1:
        raise CliError(f'--workers: expected an integer >= 1, got {args.workers}')
    if args.workers is not None and (args.serial or args.scheduler):
        raise CliError('--workers: applies to the local cluster, not to --serial or '
                       '--scheduler')
    if args.batch_size is not None and args.batch_size < 1:
        raise CliError(f'--batch-size: expected an integer >= 1, got {args.batch_size}')
    if args.scheduler:
        check_scheduler(args.scheduler)
    if not args.connect_timeout_s > 0:
        raise CliError(f'--connect-timeout-s: expected a time > 0 s, got '
                       f'{args.connect_timeout_s:g}')
    campaign = load_campaign(args.campaign, batch_size=args.batch_size)
    out = Path(args.out) if args.out else Path(Path(args.campaign).stem + '.sweep')
    png = args.png or str(out / MAP)
    if args.png:
        check_output_file(args.png, '--png')
    executor = SERIAL if args.serial else args.scheduler or LOCAL
    try:
        outcome = run_campaign(campaign, str(out), executor, args.workers,
                               progress=False if args.no_progress or args.json else None,
                               connect_timeout_s=args.connect_timeout_s)
    except KeyboardInterrupt:
        print(f'afv-ride sweep: interrupted; the finished batches are kept in {out / "parts"}: '
              'run the same command again to resume', file=sys.stderr)
        raise
    drawn = plot_mobility_map(outcome.table, png, campaign)
    summary = (summarise(outcome.table, campaign.limits) if campaign.limits is not None
               else None)
    payload = {'campaign': campaign.describe(), 'out': str(out), 'table': outcome.table_path,
               'png': png if drawn else None, 'cases': outcome.cases,
               'already_done': outcome.already_done, 'run_now': outcome.run_now,
               'batches': outcome.batches, 'batch_size': campaign.run.batch_size,
               'executor': outcome.executor, 'workers': outcome.workers,
               'wall_s': outcome.wall_s, 'timings': outcome.timings, 'summary': summary}
    if args.json:
        emit_json(payload)
        return 0
    print(f"campaign {campaign.name}: {outcome.cases} cases, {outcome.already_done} already "
          f"in {out}, {outcome.run_now} run now in {outcome.batches} batch(es) of up to "
          f"{campaign.run.batch_size} ({outcome.executor}, {outcome.workers} worker(s)); "
          f"wall time {outcome.wall_s:.1f} s")
    if summary is not None:
        print('\n'.join(summary_text(summary)))
    else:
        print('no limits asked (the campaign has no limits section): figures only, in the '
              'table')
    print(f'table: {outcome.table_path}')
    if drawn:
        print(f'mobility map: {png}')
    return 0
