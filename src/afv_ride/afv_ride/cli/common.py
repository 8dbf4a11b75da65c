"""Helpers shared by the subcommands: JSON/text output and common options."""
from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any

import numpy as np


class CliError(Exception):
    """A user-facing error: printed without a traceback, exit status 2."""


def add_json_flag(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('--json', action='store_true',
                        help='print one machine-readable JSON document on stdout instead of text')


def add_preset_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('--preset', default='plausible', metavar='paper|plausible|FILE',
                        help="model parameters: 'paper' (Tables 1 and 3 as printed), "
                             "'plausible' (Table 3 suspension stiffness and damping swapped, "
                             "ERRATA 8; default) or a YAML parameter file")


def to_jsonable(obj: Any) -> Any:
    """Convert numpy scalars/arrays and non-finite floats into plain JSON values."""
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        value = float(obj)
        return value if math.isfinite(value) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def emit_json(payload: Any) -> None:
    json.dump(to_jsonable(payload), sys.stdout, indent=2)
    sys.stdout.write('\n')


def print_table(rows: list[list[str]], header: list[str] | None = None) -> None:
    """Print a plain aligned text table."""
    table = ([header] if header else []) + rows
    widths = [max(len(str(r[i])) for r in table) for i in range(len(table[0]))]
    for n, row in enumerate(table):
        print('  '.join(str(c).rjust(w) if n or not header else str(c).ljust(w)
                        for c, w in zip(row, widths)).rstrip())
        if header and n == 0:
            print('  '.join('-' * w for w in widths))
