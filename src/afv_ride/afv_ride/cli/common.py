"""Helpers shared by the subcommands: JSON/text output and common options."""
from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from afv_dynamics.jsonable import jsonable
from afv_interfaces.errors import InputError

#: What each subcommand's ``register(sub)`` is given: ``ArgumentParser.add_subparsers()``.
Subparsers = argparse._SubParsersAction


class CliError(InputError):
    """A command's refusal of what it was given: printed without a traceback, exit status 2."""


def add_json_flag(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('--json', action='store_true',
                        help='print one machine-readable JSON document on stdout instead of text')


def emit_json(payload: Any) -> None:
    json.dump(jsonable(payload), sys.stdout, indent=2)
    sys.stdout.write('\n')


def print_table(rows: list[list[str]], header: list[str] | None = None) -> None:
    """Print a plain aligned text table."""
    table = ([header] if header else []) + rows
    widths = [max(len(str(r[i])) for r in table) for i in range(len(table[0]))]
    for n, row in enumerate(table):
        print('  '.join(str(c).rjust(w) if n or not header else str(c).ljust(w)
                        for c, w in zip(row, widths, strict=False)).rstrip())
        if header and n == 0:
            print('  '.join('-' * w for w in widths))


#: The columns of :func:`figure_rows` (simulate and ride print the same table).
FIGURE_HEADER = ['where', 'peak m/s²', 'rms m/s²', 'Wk rms m/s²', 'VDV m/s^1.75', 'MTVV m/s²',
                 'abs. power W']


def figure_rows(figures: dict[str, Any]) -> list[list[str]]:
    """Text-table rows of :func:`afv_ride.run.figures.run_figures` (same columns for simulate
    and ride).
    """
    keys = ('peak_m_s2', 'rms_m_s2', 'weighted_rms_m_s2', 'vdv_m_s1_75', 'mtvv_m_s2',
            'absorbed_power_w')
    return [[where, *(f'{f[key]:.4f}' for key in keys)] for where, f in figures.items()]
