"""Entry point of ``afv-ride``.

Each subcommand lives in its own module of this package and exposes
``register(subparsers)``, which adds its parser and sets ``func`` to a callable
``run(args) -> int``. Heavy imports (rclpy, matplotlib) happen inside ``run`` so
that ``afv-ride --help`` stays fast.

SIGINT and SIGTERM end a command with status 130 and no traceback, at any moment and
however many arrive: the first one raises ``KeyboardInterrupt`` once (where a command has
not taken the signals itself, as the ride graph and the DAQ import and replay do), later
ones are ignored while the command unwinds (:mod:`afv_interfaces.executables`).
"""
from __future__ import annotations

import argparse
import importlib
import sys

from afv_interfaces.executables import stop_signals

#: Exit status of a command stopped by SIGINT or SIGTERM.
INTERRUPTED = 130

#: Subcommand modules, in the order ``--help`` lists them.
SUBCOMMAND_MODULES = (
    'modes', 'freqresp', 'simulate', 'ride', 'daq', 'compare', 'seat_opt', 'ride_limit',
    'sweep',
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='afv-ride',
        description='AFV Ride: ride dynamics of an armoured fighting vehicle and its crew '
                    '(14-dof vehicle-occupant model, ROS 2 graph, DAQ replay, seat optimisation).',
        epilog="Run 'afv-ride COMMAND --help' for the options of one command.")
    sub = parser.add_subparsers(dest='command', metavar='COMMAND')
    sub.required = True
    for name in SUBCOMMAND_MODULES:
        importlib.import_module(f'afv_ride.cli.{name}').register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    with stop_signals(raising=True):
        try:
            return _run(argv)
        except KeyboardInterrupt:
            return INTERRUPTED


def _run(argv: list[str] | None) -> int:
    from afv_interfaces.errors import AfvRideError
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    # AfvRideError: the project's own (CliError, GraphError, every InputError); ValueError
    # and OSError stay for what the libraries raise on a user's input (YAML, numbers, files).
    except (AfvRideError, ValueError, OSError) as exc:
        print(f'afv-ride {args.command}: error: {exc}', file=sys.stderr)
        return 2


if __name__ == '__main__':
    from afv_interfaces.executables import entry
    sys.exit(entry('afv_ride.cli.main', interrupted=INTERRUPTED))
