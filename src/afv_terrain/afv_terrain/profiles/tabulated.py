"""Measured or designed profiles given as a table: CSV file of distance (m), elevation (m).

Between the rows the ground is a cubic spline (not-a-knot) and the slope is its derivative,
so the two are consistent. Before the first row and after the last the ground is flat at the
end values (slope 0): the rear wheels start behind x = 0 and see flat ground.
"""
from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from .base import ProfileError, RoadProfile, distances

COLUMNS = ('distance', 'elevation')


class TabulatedProfile(RoadProfile):
    """Spline through (distance, elevation) rows; ``length`` is the last distance."""

    def __init__(self, distance: ArrayLike, elevation: ArrayLike, source: str = '<table>') -> None:
        distance = np.asarray(distance, dtype=float)
        elevation = np.asarray(elevation, dtype=float)
        if distance.ndim != 1 or distance.shape != elevation.shape or distance.size < 2:
            raise ProfileError(f'{source}: expected two 1-D columns of equal length >= 2, got '
                               f'shapes {distance.shape} and {elevation.shape}')
        if not (np.all(np.isfinite(distance)) and np.all(np.isfinite(elevation))):
            raise ProfileError(f'{source}: expected finite distances and elevations')
        if np.any(np.diff(distance) <= 0.0):
            row = int(np.argmax(np.diff(distance) <= 0.0)) + 1
            raise ProfileError(f'{source}: distance[{row}] = {distance[row]!r}: expected strictly '
                               f'increasing distances')
        self.name = 'csv'
        self.source = source
        self.distance = distance
        self.length = float(distance[-1])
        # imported here: the profile factory (terrain settings, CLI) loads without scipy
        from scipy.interpolate import CubicSpline
        self._spline = CubicSpline(distance, elevation, bc_type='not-a-knot', extrapolate=False)
        self._ends = (float(elevation[0]), float(elevation[-1]))

    def elevation(self, x: ArrayLike) -> np.ndarray:
        x = distances(x)
        inside = self._spline(np.clip(x, self.distance[0], self.distance[-1]))
        return np.where(x < self.distance[0], self._ends[0],
                        np.where(x > self.distance[-1], self._ends[1], inside))

    def slope(self, x: ArrayLike) -> np.ndarray:
        x = distances(x)
        inside = self._spline(np.clip(x, self.distance[0], self.distance[-1]), 1)
        return np.where((x < self.distance[0]) | (x > self.distance[-1]), 0.0, inside)

    def describe(self) -> dict[str, str]:
        return {'profile': self.name, 'csv_path': self.source, 'rows': str(self.distance.size),
                'start_m': f'{self.distance[0]:g}', 'length_m': f'{self.length:g}'}


QUOTE_LIMIT = 60        # characters of a bad line quoted in an error
SEPARATORS = ((';', 'semicolons'), ('\t', 'tabs'), (',', 'commas'))


def _quoted(text: str) -> str:
    text = text.strip()
    return repr(text if len(text) <= QUOTE_LIMIT else text[:QUOTE_LIMIT - 1] + '…')


def _separator(line: str) -> tuple[str | None, str]:
    """The column separator of a file, from its first content line: semicolon, tab or comma,
    in that order (a semicolon file may hold decimal commas), else runs of whitespace (None).
    """
    for separator, name in SEPARATORS:
        if separator in line:
            return separator, name
    return None, 'whitespace'


def _cells(line: str, separator: str | None) -> list[str]:
    if separator is None:
        return line.split()
    return [cell.strip() for cell in next(csv.reader([line], delimiter=separator))]


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _number(text: str, column: str, where: str) -> float:
    try:
        value = float(text)
    except ValueError:
        hint = " (decimal point '.', not ',')" if ',' in text else ''
        raise ProfileError(f'{where}: {column}: expected a number{hint}, '
                               f'got {_quoted(text)}') from None
    if not math.isfinite(value):
        raise ProfileError(f'{where}: {column}: expected a finite number, got {text!r}')
    return value


def load_csv_profile(path: str | Path) -> TabulatedProfile:
    """Read a CSV profile: two columns, distance (m) and elevation (m); optional header row.

    Columns are separated by commas, semicolons, tabs or whitespace (found on the first
    content line, the same for the whole file). The first content line is a header only if
    none of its cells is a number. Blank lines and lines starting with '#' are skipped; a
    UTF-8 byte-order mark is ignored. Errors name the file and the line (file:line), and what
    was expected.
    """
    path = Path(path)
    try:
        # utf-8-sig: a byte-order mark (spreadsheet exports) would otherwise turn the first
        # row into a "header" and drop it.
        text = path.read_text(encoding='utf-8-sig')
    except (OSError, UnicodeDecodeError) as exc:
        reason = getattr(exc, 'strerror', None) or str(exc)
        raise ProfileError(f'{path}: cannot read profile: {reason}') from exc
    rows: list[tuple[float, float]] = []
    separator: str | None = None
    separator_name = ''         # set by the first data line
    first_content = True
    last_line = 0
    for line, raw in enumerate(text.splitlines(), start=1):
        content = raw.strip()
        if not content or content.startswith('#'):
            continue
        if not separator_name:
            separator, separator_name = _separator(content)
        cells = _cells(content, separator)
        if first_content:
            first_content = False
            if not any(_is_number(cell) for cell in cells):
                separator_name = ''     # a header; the data may be separated otherwise
                continue
        where = f'{path}:{line}'
        if len(cells) != len(COLUMNS):
            raise ProfileError(
                f'{where}: expected 2 columns (distance m, elevation m) separated by '
                f'{separator_name}, got {len(cells)}: {_quoted(content)}')
        distance = _number(cells[0], 'distance', where)
        elevation = _number(cells[1], 'elevation', where)
        if rows and distance <= rows[-1][0]:
            raise ProfileError(f'{where}: distance: expected > {rows[-1][0]!r} m (strictly '
                                   f'increasing), got {cells[0]!r}')
        rows.append((distance, elevation))
        last_line = line
    if len(rows) < 2:
        where = f'{path}:{last_line}' if rows else str(path)
        raise ProfileError(f'{where}: expected at least 2 data rows (distance m, elevation '
                               f'm), got {len(rows)}')
    table = np.array(rows)
    return TabulatedProfile(table[:, 0], table[:, 1], source=str(path))
