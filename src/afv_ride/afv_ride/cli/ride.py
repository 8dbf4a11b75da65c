"""``afv-ride ride``: the live ride graph (terrain -> dynamics -> recorder) in one process."""
from __future__ import annotations

import argparse
import json
import math
import sys
import uuid
from pathlib import Path
from typing import TYPE_CHECKING

from afv_data.bag_options import (
    CHUNK_COMPRESSIONS,
    DEFAULT_CHUNK_COMPRESSION,
    fresh_bag_path,
)

from afv_interfaces.namespaces import check_namespace
from afv_ride.cli.common import (
    FIGURE_HEADER,
    CliError,
    Subparsers,
    add_json_flag,
    emit_json,
    figure_rows,
    print_table,
)
from afv_ride.cli.live import add_live_options, start_live
from afv_ride.cli.run_options import add_run_options, check_output_file, spec_from_args

if TYPE_CHECKING:  # the graph (rclpy) is imported when the ride runs
    from afv_ride.graph import GraphRun
    from afv_ride.live import LiveServer
    from afv_ride.run.spec import RunSpec

#: Exit status of a run that ended short of its announced samples (figures of the part seen).
EXIT_INCOMPLETE = 1


def register(sub: Subparsers) -> None:
    parser = sub.add_parser(
        'ride', help='run the live ROS 2 ride graph and record it to a bag (the main job)',
        description='Compose the terrain, dynamics and recorder nodes in one process and '
                    'ride a road: the terrain node publishes the seven phase-lagged wheel '
                    'inputs, the dynamics node steps the 28-state model and publishes seat '
                    'and body accelerations, the recorder writes every topic to a rosbag2 '
                    'MCAP bag. Prints the seat and head comfort figures and saves a PNG of '
                    'seat and head acceleration vs time. DDS stays on the loopback.')
    add_run_options(parser)      # --preset and the model options too
    parser.add_argument('--record', metavar='bags/NAME',
                        help='bag directory to write (default: a fresh '
                             'bags/runs/ride_<UTC time>[_<namespace>])')
    parser.add_argument('--no-record', action='store_true', help='do not write a bag')
    parser.add_argument('--bag-compression', choices=CHUNK_COMPRESSIONS,
                        default=DEFAULT_CHUNK_COMPRESSION,
                        help='how the bag\'s MCAP chunks are stored: zstd (default, about 9x '
                             'smaller; rosbags, the mcap library and Foxglove read it) or none')
    parser.add_argument('--realtime', action='store_true',
                        help='pace the terrain on the wall clock (default: as fast as '
                             'possible on simulation time, /clock from the terrain node)')
    parser.add_argument('--compare-with', metavar='DAQ_BAG',
                        help='replay this seat-accelerometer recording (afv-ride daq import) '
                             'live beside the simulation (implies --realtime) and compare the '
                             'two seat accelerations at the end (A = recording, B = model)')
    parser.add_argument('--sensor-highpass-hz', type=float, metavar='HZ',
                        help='with --compare-with: pass the model through the recording '
                             "sensor's high-pass first (a piezo accelerometer's, e.g. 0.5 Hz), so "
                             'that its phase lead does not bias the lag and gain')
    parser.add_argument('--accept-partial', action='store_true',
                        help='with --compare-with: use a recording marked as partial (an '
                             'interrupted import) anyway; refused otherwise')
    parser.add_argument('--executor', default='events', choices=('events', 'single'),
                        help="rclpy executor of the composed graph: 'events' (EventsExecutor, "
                             "default, fastest) or 'single' (SingleThreadedExecutor)")
    parser.add_argument('--namespace', metavar='NS',
                        help='run every node of the graph under this ROS namespace (e.g. '
                             '/vehicle_1: topics /vehicle_1/terrain/wheel_inputs, ..., also '
                             '/vehicle_1/clock and /vehicle_1/diagnostics), so that several '
                             'graphs share one ROS domain without seeing each other')
    parser.add_argument('--verbose', action='store_true', help="show the nodes' INFO logs")
    parser.add_argument('--png', help='plot file (default: ride.png inside the bag directory)')
    add_live_options(parser)
    add_json_flag(parser)
    parser.set_defaults(func=run)


def check_daq_bag(path: str, accept_partial: bool = False) -> None:
    """Refuse, before the graph starts, a bag that is not a seat-accelerometer recording
    (or, unless ``accept_partial``, one marked as partial: an interrupted import).
    """
    from afv_data.bags import bag_info, require_complete

    from afv_interfaces import names
    info = bag_info(path)
    mark = require_complete(path, accept_partial=accept_partial)
    if mark is not None and not mark.complete:
        print(f'afv-ride ride: warning: {mark.describe()}; compared as it is '
              '(--accept-partial)', file=sys.stderr)
    daq_imu = names.absolute(names.DAQ_IMU)      # as the bag records it
    imu = info.topics.get(daq_imu)
    if imu is None or imu.msgtype != 'sensor_msgs/msg/Imu':
        raise CliError(f'--compare-with: bag {path} has no sensor_msgs/Imu on {daq_imu}; '
                       "import a recording with 'afv-ride daq import'")
    others = sorted(set(info.topics) - {daq_imu, names.absolute(names.DAQ_STATUS)})
    if others:
        raise CliError(f'--compare-with: bag {path} also carries {", ".join(others)}; replaying '
                       'them would feed the live graph twice (a DAQ recording has only '
                       f'{daq_imu})')


def _bag_path(args, namespace: str) -> Path | None:
    """The bag directory the run will write (nothing is created here: the recorder makes it
    when the graph starts, so a run refused before that leaves nothing behind); without
    ``--record`` a fresh one, named as the recorder names its own (``fresh_bag_path``).
    """
    if args.no_record:
        if args.record:
            raise CliError('--record and --no-record: give one of them')
        return None
    bag = Path(args.record or fresh_bag_path(namespace))
    if bag.exists():
        raise CliError(f'--record: {bag} exists already; give a new bag directory (a bag is '
                       'never overwritten)')
    return bag


def run(args: argparse.Namespace) -> int:
    spec, namespace, bag = _checked_run(args)
    live = start_live(args)     # a port that cannot be served: refused before the graph
    try:
        result = _ride(args, spec, namespace, bag, live)
    finally:
        if live is not None:
            live.stop()
    if result.interrupted:
        print(f'interrupted after {result.samples} samples'
              + (f'; the bag is closed and readable: {result.bag_path}' if result.bag_path
                 else ''), file=sys.stderr)
        return 130
    comparison = (_live_comparison(args, bag, namespace)
                  if args.compare_with and not result.incomplete else None)
    # The bag is read back block by block (figures accumulated, the plot from a min/max
    # envelope per pixel): memory does not grow with the ride's duration.
    from afv_data.end_of_run import plot_ride, summarise_ride
    summary = summarise_ride(result.collector, spec.sample_rate_hz)
    figures, png = summary.figures, None
    if figures:                 # an incomplete run may have too little to show
        png = args.png or (str(bag / 'ride.png') if bag is not None else None)
    if png:
        plot_ride(png, summary.plot_series, f'{spec.profile} at {spec.speed_kmh:g} km/h, '
                  f'preset {spec.preset} (live graph)'
                  + ('' if result.complete else ' INCOMPLETE'))
    if args.json:
        emit_json({'run': spec.describe(), **figures, 'bag': result.bag_path, 'png': png,
                   'samples': result.samples, 'real_time_factor': result.real_time_factor,
                   'wall_s': result.wall_s, 'stream': result.counters,
                   'recorded_messages': result.recorded, 'live_comfort': result.comfort,
                   'comparison': comparison, **outcome_fields(result),
                   **({'live_view': {'url': live.url, 'messages_sent': result.live}}
                      if live is not None else {})})
    else:
        _print_text(args, spec, result, figures, comparison, png)
    if result.incomplete:
        print(incomplete_message(result), file=sys.stderr)
    return EXIT_INCOMPLETE if result.incomplete else 0


def _checked_run(args: argparse.Namespace) -> tuple[RunSpec, str, Path | None]:
    """The run, its namespace and bag, every option checked before rclpy is imported and
    any node or bag exists.
    """
    spec = spec_from_args(args)
    namespace = check_namespace(args.namespace, '--namespace')
    bag = _bag_path(args, namespace)
    if args.compare_with and bag is None:
        raise CliError('--compare-with records both streams: it cannot be used with --no-record')
    if args.sensor_highpass_hz is not None:
        if not args.compare_with:
            raise CliError('--sensor-highpass-hz applies to the comparison: give '
                           '--compare-with too')
        nyquist = 0.5 * spec.sample_rate_hz
        if not (math.isfinite(args.sensor_highpass_hz) and 0.0 < args.sensor_highpass_hz < nyquist):
            raise CliError(f'--sensor-highpass-hz: expected 0 < cutoff < {nyquist:g} Hz (half the '
                           f'--sample-rate-hz), got {args.sensor_highpass_hz:g}')
    check_output_file(args.png, '--png')
    if args.compare_with:
        check_daq_bag(args.compare_with, args.accept_partial)
    return spec, namespace, bag


def _ride(args: argparse.Namespace, spec: RunSpec, namespace: str, bag: Path | None,
          live: LiveServer | None) -> GraphRun:
    """The composed graph's run (served to ``live`` while it runs)."""
    # run_id: bags of this run (recorded here or by other recorders given the same metadata)
    # share one clock, which `afv-ride compare --stamps auto` then trusts.
    metadata = json.dumps({'command': 'afv-ride ride', 'run_id': uuid.uuid4().hex,
                           'namespace': namespace, **spec.describe()})
    from afv_ride.graph import GraphError, run_graph
    realtime = args.realtime or bool(args.compare_with)
    try:
        return run_graph(spec, bag_path=None if bag is None else str(bag),
                         mode='realtime' if realtime else 'fast', run_metadata=metadata,
                         executor=args.executor, replay_bag=args.compare_with,
                         log_level='info' if args.verbose else 'warn',
                         replay_accept_partial=args.accept_partial,
                         live=live, live_wait=args.live_wait, namespace=namespace,
                         recorder_parameters={'chunk_compression': args.bag_compression})
    except GraphError as exc:
        raise CliError(str(exc)) from None


def _live_comparison(args: argparse.Namespace, bag: Path, namespace: str) -> dict:
    """The replayed recording (A) against the model's seat (B), from the ride's bag."""
    from afv_data.compare import compare_sources

    from afv_interfaces import names
    # The two streams start at different wall times (the replay when the recorder
    # subscribes, the terrain after its start delay): line up their first samples,
    # then the cross-correlation lag is that of the content.
    return compare_sources(bag, bag, topic_a=names.absolute(names.DAQ_IMU, namespace),
                           topic_b=names.absolute(names.SEAT_IMU, namespace),
                           stamps='start', highpass_b_hz=args.sensor_highpass_hz
                           ).to_dict(include_spectra=False)


def _print_text(args: argparse.Namespace, spec: RunSpec, result: GraphRun, figures: dict,
                comparison: dict | None, png: str | None) -> None:
    print(f'rode {spec.profile} at {spec.speed_kmh:g} km/h for {result.sim_duration_s:.3f} s '
          f'of simulation time ({result.samples} samples) in {result.wall_s:.2f} s wall '
          f'(real-time factor {result.real_time_factor:.2f}), preset {spec.preset}'
          + ('' if result.complete else ': INCOMPLETE RUN, figures of the part seen'))
    if figures:
        print_table(figure_rows(figures), FIGURE_HEADER)
    if result.lag.get('applicable'):
        print(lag_line(result.lag))
    problems = {k: v for k, v in result.counters.items()
                if k in ('gaps', 'backwards_stamps', 'rejected_messages') and v}
    if problems:
        print(f'input stream problems: {problems}')
    if result.bag_path:
        print(f'bag: {result.bag_path} ({sum(result.recorded.values())} messages on '
              f'{len(result.recorded)} topics)')
    if comparison is not None:
        _print_comparison(args.compare_with, comparison)
    if args.compare_with and result.incomplete:
        print(f'recording {args.compare_with} vs the model: not compared, the run is '
              'incomplete')
    if png:
        print(f'plot: {png}')


def _print_comparison(recording: str, comparison: dict) -> None:
    print(f"recording {recording} vs the model: the recording lags by "
          f"{comparison['lag_s'] * 1e3:.2f} ms, Wk-weighted r.m.s. ratio recording/model "
          f"{comparison['weighted_rms_ratio']:.4f}, correlation "
          f"{comparison['correlation']:.4f} (afv-ride compare for the full table)")
    if not comparison.get('alignment_confident', True):
        print(f"WARNING: the alignment is not confident ({comparison['alignment_reason']}); "
              'the lag and the figures may be wrong', file=sys.stderr)


def outcome_fields(result: GraphRun) -> dict:
    """JSON keys that say whether the run is complete and how it kept real time."""
    return {'complete': result.complete, 'incomplete_reason': result.incomplete,
            'completeness': result.completeness, 'real_time_lag': result.lag}


def incomplete_message(result: GraphRun) -> str:
    return (f'afv-ride ride: run incomplete ({result.incomplete}); the figures are of the '
            f'{result.samples} samples received, not of the whole run (exit status '
            f'{EXIT_INCOMPLETE})')


def lag_line(lag: dict) -> str:
    """One line on the real-time lag (wall clock at the seat output minus the sample stamp)."""
    if not lag.get('samples'):
        return 'real-time lag: no output measured'
    text = (f"real-time lag (output vs wall clock): last {lag['current_s'] * 1e3:.1f} ms, "
            f"p95 {lag['p95_s'] * 1e3:.1f} ms (last {lag['window_samples']} samples), max "
            f"{lag['max_s'] * 1e3:.1f} ms; {lag['over_limit']} of {lag['samples']} samples over "
            f"{lag['limit_s'] * 1e3:.0f} ms")
    if lag['behind']:
        text += ': WARNING, the graph did not keep real time (at the end of the run)'
    elif lag['fell_behind']:
        text += ': WARNING, the graph fell behind real time during the run'
    return text
