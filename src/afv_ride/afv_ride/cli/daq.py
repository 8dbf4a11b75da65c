"""`afv-ride daq`: import seat-accelerometer recordings into bags, replay them, repair bags.

    afv-ride daq import FILE --out BAG [--sample-rate-hz HZ] [--time-column] [--value-column N] ...
    afv-ride daq replay BAG [--playback-rate R] [--fast] [--start-offset-s S] [--loop] [--restamp]
                            [--topics T ...] [--skip-unknown-types]
    afv-ride daq recover BAG       (a bag whose writer was killed, or a split bag without
                                    metadata.yaml: re-indexed; an intact one is left alone)

Errors (a missing or unreadable bag, a start offset past the end, ...) are one line
'afv-ride daq: error: ...' (from cli/main.py) and exit status 2. An import stopped by
SIGINT/SIGTERM says how far it got in one line and exits 130 (as every afv-ride command
stopped by a signal does); its bag is marked
``completeness: interrupted``, which replay refuses without ``--accept-partial``.
"""
from __future__ import annotations

import argparse
import sys
import warnings

from afv_data.daq.options import UNITS, ImportOptions
from afv_data.daq.replay_settings import ReplaySettings

from afv_interfaces.specs import SpecError, add_options, fields, from_options
from afv_ride.cli.common import CliError, Subparsers, add_json_flag, emit_json


def register(sub: Subparsers) -> None:
    parser = sub.add_parser('daq', help='import DAQ recordings into bags and replay them',
                            description='Seat-accelerometer recordings (paper section 3.2): '
                                        'import ASCII/CSV files into rosbag2 MCAP bags, replay '
                                        'bags into the graph, repair killed bags.')
    daq_sub = parser.add_subparsers(dest='daq_command', metavar='ACTION')
    daq_sub.required = True

    imp = daq_sub.add_parser('import', help='ASCII/CSV accelerometer file -> bag (sensor_msgs/Imu)')
    imp.add_argument('file', metavar='FILE', help='ASCII/CSV recording')
    imp.add_argument('--out', required=True, metavar='BAG', help='output bag directory (new)')
    imp.add_argument('--sample-rate-hz', type=float, metavar='HZ',
                     help='sample rate [Hz] of a file without a time column (paper: 100000)')
    imp.add_argument('--time-column', action='store_true',
                     help='the first column is time [s]; the acceleration is the last column '
                          'unless --value-column says otherwise. Without it (and without '
                          '--value-column) the first column of a file of several columns is '
                          'taken as time when the header names it (time, t, time_s, time [s], '
                          'with or without #) or when it increases with a uniform step; the '
                          'import says so on stderr and in the bag (time_column: detected)')
    imp.add_argument('--value-column', type=int, metavar='N',
                     help='0-based column of the acceleration. Without it: a one-column file '
                          'is the acceleration (give --sample-rate-hz); with --time-column, or '
                          'a first column detected as time, the last column is; any other file of '
                          'several columns needs --time-column and/or --value-column (refused '
                          'otherwise). With --value-column and --sample-rate-hz the first column '
                          'is not read as time')
    imp.add_argument('--units', default=ImportOptions.units, choices=UNITS,
                     help=f'units of the acceleration column (default {ImportOptions.units})')
    imp.add_argument('--sensitivity-mv-per-g', type=float, metavar='X',
                     help='sensor sensitivity for --units V [mV/g]')
    imp.add_argument('--full-scale', type=float, metavar='X',
                     help='sensor range in the units of the file (e.g. 50 with --units g): a '
                          'larger |value| is refused with its line. Without it, values beyond '
                          'any accelerometer (2e6 m/s^2, about 200000 g) are refused')
    imp.add_argument('--cutoff-hz', type=float, default=ImportOptions.cutoff_hz, metavar='HZ',
                     help='zero-phase Butterworth low-pass cut-off [Hz] (default '
                          f'{ImportOptions.cutoff_hz:g}; the paper: 100)')
    imp.add_argument('--order', type=int, default=ImportOptions.order,
                     help=f'Butterworth order (default {ImportOptions.order})')
    imp.add_argument('--publish-rate-hz', type=float, default=ImportOptions.publish_rate_hz,
                     metavar='HZ', help='rate of the Imu messages in the bag [Hz] (default '
                                        f'{ImportOptions.publish_rate_hz:g})')
    imp.add_argument('--keep-offset', action='store_true',
                     help='do not subtract the mean of the record')
    imp.add_argument('--sensor', default=ImportOptions.sensor,
                     help='sensor description (stored in the bag)')
    imp.add_argument('--location', default=ImportOptions.location,
                     help='mounting location (stored in the bag; default '
                          f'{ImportOptions.location!r})')
    imp.add_argument('--start-time-ns', type=int, metavar='NS',
                     help='recording start, ns since the epoch (default: file modification time)')
    imp.add_argument('--jitter-tolerance', type=float, default=ImportOptions.jitter_tolerance,
                     help='allowed relative deviation of a time step (default '
                          f'{ImportOptions.jitter_tolerance:g})')
    imp.add_argument('--clip-run-length', type=int, default=ImportOptions.clip_run_length,
                     help='identical samples at the maximum or at the minimum that count as '
                          f'clipping (default {ImportOptions.clip_run_length})')
    imp.add_argument('--no-progress', action='store_true', help='no progress bar on stderr')
    add_json_flag(imp)
    imp.set_defaults(func=run_import)

    rep = daq_sub.add_parser('replay', help='play a recording bag into the ROS graph',
                             description='Play a recording bag into the ROS graph; with --loop '
                                         'until Ctrl-C or SIGTERM (a clean stop: summary '
                                         'printed, exit status 0).')
    rep.add_argument('bag', metavar='BAG')
    # --playback-rate, --fast, --start-offset-s, --loop, ...: the replay node's parameters;
    # defaults, units and ranges from their one spec
    add_options(rep, ReplaySettings)
    rep.add_argument('--topics', nargs='+', metavar='TOPIC',
                     help='play only these topics (default: every topic of the bag, e.g. also '
                          '/rosout and /parameter_events of a "ros2 bag record -a" bag). A '
                          'relative name in the bag (AAA) is played resolved, as by ros2 bag '
                          'play (/AAA); --topics AAA and --topics /AAA both select it')
    add_json_flag(rep)
    rep.set_defaults(func=run_replay)

    rec = daq_sub.add_parser('recover', help='repair a bag whose writer was killed; re-index a '
                                             'split bag (several .mcap files) without metadata')
    rec.add_argument('bag', metavar='BAG')
    add_json_flag(rec)
    rec.set_defaults(func=run_recover)


def import_options(args: argparse.Namespace) -> ImportOptions:
    """The options of ``daq import``; an option left out keeps the dataclass's default."""
    default = ImportOptions
    return ImportOptions(
        sample_rate_hz=args.sample_rate_hz,
        time_column=True if args.time_column else default.time_column,
        value_column=args.value_column, units=args.units,
        sensitivity_mv_per_g=args.sensitivity_mv_per_g, full_scale=args.full_scale,
        cutoff_hz=args.cutoff_hz, order=args.order, publish_rate_hz=args.publish_rate_hz,
        remove_offset=False if args.keep_offset else default.remove_offset,
        sensor=args.sensor, location=args.location, recording_start_ns=args.start_time_ns,
        jitter_tolerance=args.jitter_tolerance, clip_run_length=args.clip_run_length,
        progress=False if args.no_progress else default.progress)


def run_import(args: argparse.Namespace) -> int:
    """Import; SIGINT/SIGTERM stop it between two messages (the process's
    :class:`~afv_interfaces.executables.StopRequest`, the importer's ``should_stop``).

    A first column detected as time is said in one line on stderr (and in the bag), and so
    is the acceleration column taken from a file of three or more columns without
    ``--value-column``.
    Interrupted: one line on stderr (samples written of expected, the bag, what to do),
    the bag closed and marked ``completeness: interrupted`` (with ``--json`` its report is
    printed too), exit status 130 for SIGINT and SIGTERM alike (one convention for every
    afv-ride command that a signal stopped).
    """
    from afv_data.daq import DaqWarning, ImportInterrupted, import_recording

    from afv_interfaces.executables import StopRequest
    options = import_options(args)
    interrupted = None
    with warnings.catch_warnings(), StopRequest() as stop:
        warnings.simplefilter('ignore', DaqWarning)     # reported below, once
        try:
            report = import_recording(args.file, args.out, options, should_stop=stop)
        except ImportInterrupted as exc:
            interrupted, report = exc, exc.report
    if report is not None and report.time_column_note:
        print(f'afv-ride daq import: {report.time_column_note} (detected; --value-column N '
              '--sample-rate-hz HZ reads the file otherwise)', file=sys.stderr)
    if report is not None and args.value_column is None and report.source_columns >= 3:
        # more columns than time and acceleration: which one was taken is no longer obvious
        print(f'afv-ride daq import: value column: {report.value_column} of '
              f'{report.source_columns} ({report.value_column_note}; --value-column N takes '
              'another)', file=sys.stderr)
    for text in report.warnings if report is not None else ():
        print(f'afv-ride daq import: warning: {text}', file=sys.stderr)
    if interrupted is not None:
        if args.json and report is not None:
            emit_json(report.to_dict())
        print(f'afv-ride daq import: {interrupted}', file=sys.stderr)
        return 130
    if args.json:
        emit_json(report.to_dict())
    else:
        print(f'{report.source}: {report.sample_count} samples at {report.sample_rate_hz:g} Hz '
              f'({report.duration_s:g} s, {report.header_lines} header lines), offset '
              f'{report.offset_removed:.6g} m/s^2 removed')
        print(f'-> {report.bag}: {report.published_count} sensor_msgs/Imu on {report.topic} at '
              f'{report.publish_rate_hz:g} Hz')
    return 0


#: Name (and logger name) of the replay node; its log lines are left to this command.
REPLAY_NODE_NAME = 'daq_replay'


def _check_replay_bag(args: argparse.Namespace):
    """What can be refused before ROS starts: a missing, unreadable or empty bag, a
    ``--start-offset-s`` past its last message, a ``--topics`` name not in it, a message type
    not installed (without ``--skip-unknown-types``). Raises (one line, exit 2); returns
    ``(info, topics to play, skipped (topic, type))``.
    """
    from afv_data.bags import bag_info, require_complete

    from afv_ride.nodes.daq_replay_node import select_topics, start_offset_error
    info = bag_info(args.bag)      # BagNotFoundError / BagTruncatedError name the bag
    mark = require_complete(args.bag, accept_partial=args.accept_partial)
    if mark is not None and not mark.complete:
        print(f'afv-ride daq replay: warning: {mark.describe()}; replayed as it is '
              '(--accept-partial)', file=sys.stderr)
    if not info.message_count:
        raise CliError(f'bag {args.bag} has no messages')
    refusal = start_offset_error(args.bag, args.start_offset_s, info, option='--start-offset-s')
    if refusal is not None:          # the node's own check, worded for this command
        raise CliError(str(refusal))
    selected, skipped = select_topics(args.bag, info, list(args.topics or []),
                                      args.skip_unknown_types,
                                      options=('--topics', '--skip-unknown-types'))
    for topic, msgtype in skipped:
        print(f'afv-ride daq replay: warning: {topic} skipped: its type {msgtype} is not '
              f'installed ({info.topics[topic].message_count} messages not played)',
              file=sys.stderr)
    return info, selected, skipped


def replay_settings(args: argparse.Namespace) -> ReplaySettings:
    """The replay's settings from its options; a value out of range is refused (exit 2)."""
    for f in fields(ReplaySettings):
        try:
            f.check(getattr(args, f.name))
        except SpecError:
            value = getattr(args, f.name)
            shown = f'{value:g}' if isinstance(value, float) else repr(value)
            raise CliError(f'{f.option}: expected {f.expectation()}, got {shown}') from None
    return from_options(ReplaySettings, args)


def run_replay(args: argparse.Namespace) -> int:
    """Play the bag; Ctrl-C and SIGTERM stop it cleanly (summary printed, exit status 0).

    A signal before ROS starts (while the bag is checked) ends the command like Ctrl-C
    anywhere else in ``afv-ride`` (status 130, no traceback). From then on a signal only
    asks the node's spin (:func:`afv_interfaces.runner.spin_node`) to stop between two
    callbacks: an exception raised inside a timer callback could land between a publish and
    its count, and the summary would then say one message less than the subscribers got.
    Errors: one line, exit 2; with ``--json`` the result document (with its ``error``) is
    printed first.
    """
    from afv_interfaces.executables import StopRequest
    settings = replay_settings(args)
    info, selected, skipped = _check_replay_bag(args)
    with StopRequest():             # to the end: the summary is printed whatever follows
        status, result = _replay(args, settings, info, selected)
        if status:                  # the node refused to start: said in one line already
            return status
        result['skipped_topics'] = dict(skipped)
        if args.json:
            emit_json(result)
        if result['error']:
            raise CliError(result['error'])
        if not args.json:
            print(f'{args.bag}: {result["published"]} messages replayed')
    return 0


def _replay(args: argparse.Namespace, settings: ReplaySettings, info,
            selected: list[str]) -> tuple[int, dict]:
    """Run the replay node through the runner; ``(status, result document)``."""
    from rclpy.logging import LoggingSeverity, get_logger_level, set_logger_level
    from rclpy.parameter import Parameter

    from afv_interfaces.ros_parameters import to_parameters
    from afv_interfaces.runner import spin_node
    from afv_ride.nodes.daq_replay_node import DaqReplayNode, resolve_topic_name

    if not args.json:
        count = sum(info.topics[t].message_count for t in selected)
        # a bag's relative name goes out resolved in the root namespace (as ros2 bag play)
        shown = [t if t.startswith('/') else f'{t} (as {resolve_topic_name(t)})'
                 for t in selected]
        print(f'replaying {args.bag}: {count} messages, {info.duration_s:.6g} s, '
              f'on {", ".join(shown)}'
              + (' (fast, publishing /clock)' if args.fast else f' at {args.playback_rate:g}x'),
              file=sys.stderr)
    built: list[DaqReplayNode] = []
    log_level: list[int] = []

    def build() -> DaqReplayNode:
        # the node logs its start, end and errors; this command reports them once itself
        log_level.append(get_logger_level(REPLAY_NODE_NAME))
        set_logger_level(REPLAY_NODE_NAME, LoggingSeverity.FATAL)
        built.append(DaqReplayNode(parameter_overrides=[
            Parameter('bag_path', value=str(args.bag)), Parameter('topics', value=list(selected)),
            *to_parameters(ReplaySettings, settings.to_dict())]))
        return built[0]
    try:
        # stopped: nothing is published after the signal (close), the final status goes out
        status = spin_node(build, f'afv-ride {args.command}', [], until=lambda node: node.done,
                           linger_s=5.0, on_stop=DaqReplayNode.close)
    finally:
        if log_level:
            set_logger_level(REPLAY_NODE_NAME, log_level[0])
    node = built[0] if built else None
    return status, {'bag': str(args.bag), 'published': node.published if node else 0,
                    'messages_in_bag': node.total if node else 0,
                    'topics': list(node.played_topics) if node else list(selected),
                    'loops': node.loops if node else 0, 'done': bool(node and node.done),
                    'error': node.error if node else None}


def run_recover(args: argparse.Namespace) -> int:
    from afv_data.bags import bag_completeness, bag_info, recover_bag
    report = recover_bag(args.bag)
    mark = bag_completeness(report.path)     # an intact file may still hold part of the data
    partial = mark is not None and not mark.complete
    if report.already_complete:     # nothing recovered: report what the intact bag holds
        info = bag_info(report.path)
        counts = {topic: t.message_count for topic, t in info.topics.items()}
        messages = info.message_count
    else:
        counts, messages = dict(report.counts), report.message_count
    payload = {'bag': str(report.path),
               'already_complete': report.already_complete and not partial,
               'messages': messages, 'counts': counts,
               'chunks': report.chunks_recovered, 'bytes_lost': report.bytes_lost,
               'original_file': str(report.original_file),
               'files': [str(f) for f in report.files], 'reindexed': report.reindexed,
               'damaged_files': [str(f) for f in report.damaged_files],
               'completeness': (mark.state if mark is not None else None) or 'complete',
               'samples_written': mark.samples_written if partial else None,
               'samples_expected': mark.samples_expected if partial else None}
    again = ('import the recording again' if mark is not None and mark.kind == 'import'
             else 'record the run again')
    partial_text = (f'; but {mark.describe()}: {again} for all of it, or use this bag with '
                    '--accept-partial' if partial else '')
    if args.json:
        emit_json(payload)
    elif report.already_complete and partial:
        print(f'{report.path}: {messages} messages, nothing to repair{partial_text}')
    elif report.already_complete:
        print(f'{report.path}: complete ({messages} messages), nothing to do')
    elif report.reindexed:          # a split bag: ros2 bag reindex, plus repairs
        repaired = (f'; {len(report.damaged_files)} damaged file(s) repaired '
                    f'({report.chunks_recovered} chunks kept, {report.bytes_lost} bytes at the '
                    'end lost), the originals kept as '
                    + ', '.join(str(f) for f in report.damaged_files)
                    if report.damaged_files else '')
        print(f'{report.path}: {report.message_count} messages in {len(report.files)} files '
              f're-indexed (metadata.yaml rebuilt){repaired}{partial_text}')
    elif report.message_count == 0:     # killed before its first chunk reached the disk
        print(f'{report.path}: no messages had been written when the writer stopped (topics: '
              f'{", ".join(sorted(counts)) or "none"}); it is now a valid empty bag; the '
              f'damaged file is kept as {report.original_file}{partial_text}')
    else:
        print(f'{report.path}: {report.message_count} messages in {report.chunks_recovered} '
              f'chunks recovered, {report.bytes_lost} bytes at the end lost; the damaged file '
              f'is kept as {report.original_file}{partial_text}')
    return 0
