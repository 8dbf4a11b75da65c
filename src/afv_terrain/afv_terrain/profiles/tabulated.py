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
from scipy.interpolate import CubicSpline

from .base import ProfileError, ProfileFileError, RoadProfile, distances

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


def _number(text: str, column: str, where: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise ProfileFileError(f'{where}: {column}: expected a number, got {text!r}') from None
    if not math.isfinite(value):
        raise ProfileFileError(f'{where}: {column}: expected a finite number, got {text!r}')
    return value


def _is_header(row: list[str]) -> bool:
    try:
        float(row[0])
    except ValueError:
        return True
    return False


def load_csv_profile(path: str | Path) -> TabulatedProfile:
    """Read a CSV profile: columns distance (m), elevation (m); optional header row.

    Blank lines and lines starting with '#' are skipped. Errors name the file, the line, the
    column and the value.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding='utf-8')
    except (OSError, UnicodeDecodeError) as exc:
        reason = getattr(exc, 'strerror', None) or str(exc)
        raise ProfileFileError(f'{path}: cannot read profile: {reason}') from exc
    rows: list[tuple[float, float]] = []
    seen_first = False
    for line, row in enumerate(csv.reader(text.splitlines()), start=1):
        row = [cell.strip() for cell in row]
        if not any(row) or row[0].startswith('#'):
            continue
        if not seen_first:
            seen_first = True
            if _is_header(row):
                continue
        where = f'{path}:{line}'
        if len(row) < 2:
            raise ProfileFileError(f'{where}: expected 2 columns ({", ".join(COLUMNS)}), '
                                   f'got {len(row)}: {",".join(row)!r}')
        distance = _number(row[0], 'distance', where)
        elevation = _number(row[1], 'elevation', where)
        if rows and distance <= rows[-1][0]:
            raise ProfileFileError(f'{where}: distance: expected > {rows[-1][0]!r} m (strictly '
                                   f'increasing), got {row[0]!r}')
        rows.append((distance, elevation))
    if len(rows) < 2:
        raise ProfileFileError(f'{path}: expected at least 2 data rows, got {len(rows)}')
    table = np.array(rows)
    return TabulatedProfile(table[:, 0], table[:, 1], source=str(path))
