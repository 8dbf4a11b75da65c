"""The ``--live`` options of ``afv-ride ride``: serve the running graph to Foxglove."""
from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING

from afv_ride.cli.common import CliError

if TYPE_CHECKING:  # the live view's server is imported only for --live
    from afv_ride.live import LiveServer

#: The layout to open in the Foxglove app (README "Live view").
LAYOUT = 'docs/foxglove/afv_ride_layout.json'


def add_live_options(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group('live view (Foxglove WebSocket, README "Live view")')
    group.add_argument('--live', action='store_true',
                       help='serve every topic of the graph while it runs to the Foxglove app '
                            '(or Lichtblick): Open connection > Foxglove WebSocket > '
                            'ws://127.0.0.1:8765; with --realtime to watch the ride as it goes')
    group.add_argument('--live-port', type=int, metavar='PORT',
                       help='TCP port of the live view (default 8765; 0: any free port, printed)')
    group.add_argument('--live-host', metavar='ADDRESS',
                       help='address the live view listens on (default 127.0.0.1: this machine '
                            'only; 0.0.0.0 serves the network)')
    group.add_argument('--live-wait', action='store_true',
                       help='start the ride only once a viewer has subscribed to a topic')


def start_live(args: argparse.Namespace) -> LiveServer | None:
    """The started :class:`afv_ride.live.LiveServer` of ``--live`` (None without it); says
    where it listens on stderr (stdout stays the run's output).
    """
    if not args.live:
        given = [name for name, value in (('--live-port', args.live_port),
                                          ('--live-host', args.live_host),
                                          ('--live-wait', args.live_wait)) if value]
        if given:
            raise CliError(f'{", ".join(given)}: options of the live view; give --live too')
        return None
    from afv_ride.live import DEFAULT_HOST, DEFAULT_PORT, LiveServer, is_loopback
    host = args.live_host or DEFAULT_HOST
    server = LiveServer(host, DEFAULT_PORT if args.live_port is None else args.live_port)
    where = ('' if is_loopback(host) else
             f'; WARNING: {host} is not a loopback address, the graph is visible from the network')
    print(f'live view: {server.url} (Foxglove or Lichtblick: Open connection > Foxglove '
          f'WebSocket; layout {LAYOUT}){where}', file=sys.stderr, flush=True)
    if args.live_wait:
        print('live view: waiting for a viewer to subscribe before the ride starts (Ctrl-C to '
              'stop)', file=sys.stderr, flush=True)
    return server
