"""Entry point of ``afv-ride``.

Each subcommand lives in its own module of this package and exposes
``register(subparsers)``, which adds its parser and sets ``func`` to a callable
``run(args) -> int``. Every command's parser is built at start, so a subcommand module
imports at its top only what its parser reads (settings, options and their defaults: light
modules, numpy at most); heavy imports (rclpy, scipy, matplotlib, rosbags, pyarrow, dask)
happen inside ``run``, and the packages re-export lazily (:mod:`afv_interfaces.lazy`), so
that ``afv-ride --help`` and ``afv-ride COMMAND --help`` stay fast
(tests/test_cli_startup_imports.py, bench/bench_cli_startup.py).

SIGINT and SIGTERM end a command with status 130 and no traceback, at any moment and
however many arrive: the first one raises ``KeyboardInterrupt`` once (where a command has
not taken the signals itself, as the ride graph and the DAQ import and replay do), later
ones are ignored while the command unwinds (:mod:`afv_interfaces.executables`).
"""
from __future__ import annotations

import argparse
import importlib
import math
import sys
from collections.abc import Iterator, Sequence
from typing import NoReturn

from afv_interfaces.executables import stop_signals

#: Exit status of a command stopped by SIGINT or SIGTERM.
INTERRUPTED = 130

#: Subcommand modules, in the order ``--help`` lists them.
SUBCOMMAND_MODULES = (
    'modes', 'freqresp', 'simulate', 'ride', 'daq', 'compare', 'seat_opt', 'ride_limit',
    'sweep',
)


class OneLineParser(argparse.ArgumentParser):
    """A parser whose errors are one line, ``afv-ride CMD: error: ...; see afv-ride CMD
    --help``, exit 2 (argparse would print the whole usage block first). The subcommands'
    parsers are of this class too (``add_subparsers`` makes them of the parent's class).
    """

    #: The innermost parser of the command line being parsed (it names the command).
    innermost: OneLineParser | None = None

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        # every ``type=float`` option of this parser (and its groups): NaN and infinity
        # refused like any other non-number (a spec's options have their own check, which
        # names the range: afv_interfaces.specs.parse_number)
        self.register('type', float, finite_float)

    def parse_known_args(self, args: Sequence[str] | None = None,
                         namespace: argparse.Namespace | None = None
                         ) -> tuple[argparse.Namespace, list[str]]:
        OneLineParser.innermost = self      # a subcommand's parser starts after its parent's
        return super().parse_known_args(args, namespace)

    def error(self, message: str) -> NoReturn:
        self.exit(2, f'{self.prog}: error: {message}; see {self.prog} --help\n')


def finite_float(text: str) -> float:
    """A number option's value: a finite float (argparse names the option on refusal)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'expected a number, got {text!r}') from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f'expected a finite number, got {text!r}')
    return value


def parse_command_line(parser: argparse.ArgumentParser,
                       argv: list[str] | None) -> argparse.Namespace:
    """``parser.parse_args``, an unknown option named by the command it was given to."""
    args, extra = parser.parse_known_args(argv)
    if extra:
        (OneLineParser.innermost or parser).error(f'unrecognized arguments: {" ".join(extra)}')
    return args


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
        prog='afv-ride',
        description='AFV Ride: ride dynamics of an armoured fighting vehicle and its crew '
                    '(14-dof vehicle-occupant model, ROS 2 graph, DAQ replay, seat optimisation).',
        epilog="Run 'afv-ride COMMAND --help' for the options of one command.")
    sub = parser.add_subparsers(dest='command', metavar='COMMAND')
    sub.required = True
    for name in SUBCOMMAND_MODULES:
        importlib.import_module(f'afv_ride.cli.{name}').register(sub)
    return parser


def walk_commands(parser: argparse.ArgumentParser, prefix: tuple[str, ...] = ()
                  ) -> Iterator[tuple[tuple[str, ...], argparse.ArgumentParser]]:
    """``(argv prefix, parser)`` of every command and nested subcommand of ``parser``
    (``('daq', 'import')``, ...), for the tests and benches that cover them all.
    """
    for action in parser._actions:             # argparse keeps its subparsers here only
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield (*prefix, name), sub
                yield from walk_commands(sub, (*prefix, name))


def main(argv: list[str] | None = None) -> int:
    with stop_signals(raising=True):
        try:
            return _run(argv)
        except KeyboardInterrupt:
            return INTERRUPTED


def _run(argv: list[str] | None) -> int:
    from afv_interfaces.errors import InputError, internal_error, missing_ros
    parser = build_parser()
    args = parse_command_line(parser, argv)
    prog = f'afv-ride {args.command}'
    try:
        return int(args.func(args) or 0)
    # The project's own refusals of an input (raised where it is checked, every library
    # error on a user's input converted there): one line, status 2.
    except InputError as exc:
        print(f'{prog}: error: {exc}', file=sys.stderr)
        return 2
    except Exception as exc:
        # A graph command where ROS 2 cannot be imported: the environment, not a bug.
        if missing_ros(exc):
            print(f'{prog}: error: this command needs ROS 2 Jazzy ({exc}); run it with the '
                  'Python of a ROS 2 Jazzy install, or in the .venv that scripts/setup.sh '
                  'makes', file=sys.stderr)
            return 2
        # Anything else is a bug: said so, with where the traceback went, status 1.
        print(internal_error(prog, exc), file=sys.stderr)
        return 1


if __name__ == '__main__':
    from afv_interfaces.executables import entry
    sys.exit(entry('afv_ride.cli.main', interrupted=INTERRUPTED))
