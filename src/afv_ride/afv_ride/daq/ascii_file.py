"""Read ASCII/CSV accelerometer files in blocks, with validation (no rclpy).

Layout: optional header lines, then one sample per line, either one column
(acceleration, at a sample rate given by the caller) or time [s] + acceleration
(``time_column=True``; more columns: ``value_column`` picks the acceleration).
Separators: semicolon, comma or whitespace (in that order of precedence),
detected per line; the first data line fixes the one of the file.

* Header lines: every line before the first data line (they are counted and
  reported, never interpreted). The first data line is the first non-blank
  line whose every field parses as a float (``nan``/``inf`` included, so a
  non-finite first sample is the non-finite error, not a header) *and* whose
  next non-blank line has the same shape (same separator, same number of
  fields; that line's values are not checked here), or that is the last
  non-blank line. So ``Info: channel 1``, ``Inf = overload``, ``NaN values:
  0`` or ``2024-01-01 12:00 recorded`` are header lines, and so is a lone
  number such as ``100000`` followed by two-column data. Header lines that
  parse as numbers are reported in a warning, since the rule also takes a
  first sample with the wrong number of fields (and the line before it) as
  header. Limit: two or more numeric header lines of the same shape in a row
  are taken as data (and the first line of another shape is then the
  wrong-field-count error). After the first data line, a line that does not
  parse is an error naming file, line and value; blank lines are skipped and
  counted.
* Checks (errors, :class:`DaqFileError`): wrong number of fields, unparsable
  or non-finite values, time not strictly increasing, an interval that differs
  from the nominal one by more than ``jitter_tolerance`` (relative), no samples.
* Clipping (warning, :class:`DaqWarning`): runs of at least
  ``clip_run_length`` identical samples at the maximum of the record, and,
  separately, at its minimum (a sensor or DAQ range need not be symmetric: each
  side is checked against its own extreme). One warning per side, naming the
  first run's line, its length and the value; every run is in
  :attr:`ScanResult.clipped_runs`. An all-zero record is not reported.

:func:`scan_file` makes the first, validating pass (bounded memory);
:func:`iter_values` then yields the values block by block.
"""
from __future__ import annotations

import itertools
import math
import os
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from afv_ride.daq.errors import DaqFileError, DaqWarning

DEFAULT_BLOCK_LINES = 100_000


@dataclass
class FileLayout:
    """What the first lines of a file say about it."""
    path: Path
    header_lines: int
    separator: str | None          # None: whitespace
    columns: int
    first_data_line: int           # 1-based
    numeric_header_lines: tuple[int, ...] = ()   # header lines that parse as numbers (1-based)


@dataclass
class ScanResult:
    """Result of the validating pass over a recording file."""
    layout: FileLayout
    sample_count: int
    blank_lines: int
    first_time_s: float            # 0 for one-column files
    last_time_s: float
    sample_rate_hz: float          # given, or (n - 1) / (t_last - t_first)
    mean: float                    # of the raw values (file units)
    max_abs: float                 # of the raw values (file units)
    maximum: float                 # of the raw values (file units)
    minimum: float                 # of the raw values (file units)
    # flat runs at the maximum or the minimum, by line: (line, length, value)
    clipped_runs: list[tuple[int, int, float]] = field(default_factory=list)
    warnings: list[DaqWarning] = field(default_factory=list)

    @property
    def duration_s(self) -> float:
        return self.sample_count / self.sample_rate_hz


def _split(line: str, separator: str | None) -> list[str]:
    if separator is None:
        return line.split()
    return [part.strip() for part in line.strip().split(separator)]


def _separator(line: str) -> str | None:
    if ';' in line:
        return ';'
    if ',' in line:
        return ','
    return None


def _all_numbers(fields: list[str]) -> bool:
    """Every field parses as a float (nan and inf included: they are data, then an error)."""
    try:
        for text in fields:
            float(text)
    except ValueError:
        return False
    return bool(fields)


def detect_layout(path: str | Path, max_header_lines: int = 10_000) -> FileLayout:
    """Find the header lines, the separator and the column count (rule: module docstring)."""
    path = Path(path)
    if not path.exists():
        raise DaqFileError(path, None, 'file does not exist')
    candidate: tuple[int, str | None, int] | None = None     # (line, separator, fields)
    numeric_headers: list[int] = []
    with path.open('r', encoding='utf-8', errors='replace') as f:
        for number, line in enumerate(f, start=1):
            if not line.strip():
                if candidate is None and number > max_header_lines:
                    break
                continue
            separator = _separator(line)
            fields = _split(line, separator)
            if candidate is not None:
                if (separator, len(fields)) == candidate[1:]:
                    break                    # the candidate is followed by a line of its shape
                numeric_headers.append(candidate[0])
                candidate = None
            if number > max_header_lines:
                break
            if _all_numbers(fields):
                candidate = (number, separator, len(fields))
    if candidate is not None:
        first, separator, columns = candidate
        return FileLayout(path, first - 1, separator, columns, first, tuple(numeric_headers))
    raise DaqFileError(path, None, 'no numeric data line found (only header or blank lines; a '
                       'data line has a number in every field, separated by semicolons, '
                       'commas or whitespace)')


def _parse_block(path: Path, lines: list[str], first_line: int, layout: FileLayout,
                 ) -> tuple[np.ndarray, np.ndarray, int]:
    """Parse ``lines`` into an (n, columns) array; returns (values, line numbers, blanks)."""
    numbers = np.arange(first_line, first_line + len(lines))
    keep = np.fromiter((bool(line.strip()) for line in lines), dtype=bool, count=len(lines))
    blanks = int(len(lines) - keep.sum())
    if blanks:
        lines = list(itertools.compress(lines, keep))
        numbers = numbers[keep]
    text = ' '.join(lines)
    if layout.separator is not None:
        text = text.replace(layout.separator, ' ')
    tokens = text.split()
    ok = len(tokens) == len(lines) * layout.columns
    values = None
    if ok:
        try:
            values = np.array(tokens, dtype=float).reshape(len(lines), layout.columns)
        except ValueError:
            ok = False
    if not ok:   # slow path: find the first bad line and say what is wrong with it
        for line, number in zip(lines, numbers):
            fields = _split(line, layout.separator)
            if len(fields) != layout.columns:
                raise DaqFileError(path, int(number), f'{len(fields)} fields, expected '
                                   f'{layout.columns} (as on line {layout.first_data_line}): '
                                   f'{line.strip()!r}')
            for column, text_value in enumerate(fields, start=1):
                try:
                    float(text_value)
                except ValueError:
                    raise DaqFileError(path, int(number), f'column {column}: {text_value!r} is '
                                       'not a number') from None
        raise DaqFileError(path, int(numbers[0]), 'block could not be parsed')  # pragma: no cover
    bad = ~np.isfinite(values)
    if bad.any():
        row, column = np.argwhere(bad)[0]
        text_value = _split(lines[row], layout.separator)[column]
        raise DaqFileError(path, int(numbers[row]), f'column {column + 1}: non-finite value '
                           f'{text_value} (expected a finite number)')
    return values, numbers, blanks


def iter_raw_blocks(layout: FileLayout, block_lines: int = DEFAULT_BLOCK_LINES,
                    on_bytes: Callable[[int], None] | None = None,
                    ) -> Iterator[tuple[np.ndarray, np.ndarray, int]]:
    """Yield ``(values (n, columns), line numbers, blank lines)`` blocks of the data lines."""
    path = layout.path
    with path.open('r', encoding='utf-8', errors='replace') as f:
        for _ in range(layout.header_lines):
            line = f.readline()
            if on_bytes:
                on_bytes(len(line))
        first = layout.header_lines + 1
        while True:
            lines = list(itertools.islice(f, block_lines))
            if not lines:
                return
            if on_bytes:
                on_bytes(sum(len(line) for line in lines))
            yield _parse_block(path, lines, first, layout)
            first += len(lines)


class _FlatRuns:
    """Runs of >= ``min_length`` identical samples at the running maximum or minimum.

    Fed block by block (a run may span blocks); keeps only the runs that can
    still end up at the record's maximum or minimum (those only grow apart).
    """

    def __init__(self, min_length: int) -> None:
        self.min_length = min_length
        self.maximum, self.minimum = -math.inf, math.inf
        self.runs: list[tuple[int, int, float]] = []      # (line, length, value)
        self.value: float | None = None                    # the open run, carried over blocks
        self.length = self.line = 0

    def _extreme(self, value):
        return (value >= self.maximum) | (value <= self.minimum)

    def _close(self) -> None:
        if self.value is not None and self.length >= self.min_length and self._extreme(self.value):
            self.runs.append((self.line, self.length, self.value))
        self.value = None

    def add(self, x: np.ndarray, numbers: np.ndarray) -> None:
        high, low = float(np.max(x)), float(np.min(x))
        if high > self.maximum or low < self.minimum:
            self.maximum, self.minimum = max(self.maximum, high), min(self.minimum, low)
            self.runs = [r for r in self.runs if self._extreme(r[2])]
        starts = np.concatenate(([0], np.flatnonzero(x[1:] != x[:-1]) + 1))
        lengths = np.diff(np.concatenate((starts, [len(x)])))
        first = float(x[0])
        if self.value is not None and first == self.value:
            self.length += int(lengths[0])                 # the open run goes on
        else:
            self._close()
            self.value, self.length, self.line = first, int(lengths[0]), int(numbers[0])
        if len(starts) == 1:
            return
        self._close()
        values = x[starts[1:-1]]
        for i in np.flatnonzero((lengths[1:-1] >= self.min_length) & self._extreme(values)) + 1:
            self.runs.append((int(numbers[starts[i]]), int(lengths[i]), float(x[starts[i]])))
        self.value = float(x[starts[-1]])
        self.length, self.line = int(lengths[-1]), int(numbers[starts[-1]])

    def finish(self) -> tuple[list[tuple[int, int, float]], list[tuple[int, int, float]]]:
        """(runs at the maximum, runs at the minimum); a constant record counts once."""
        self._close()
        if self.maximum == self.minimum == 0.0:
            return [], []
        top = [r for r in self.runs if r[2] == self.maximum]
        bottom = [r for r in self.runs if r[2] == self.minimum and self.minimum != self.maximum]
        return top, bottom


def _columns(layout: FileLayout, time_column: bool, value_column: int | None) -> tuple[int | None, int]:
    path = layout.path
    if time_column:
        if layout.columns < 2:
            raise DaqFileError(path, layout.first_data_line, f'time_column needs 2 columns (time, '
                               f'acceleration); the file has {layout.columns}')
        time_index: int | None = 0
    else:
        time_index = None
    if value_column is None:
        if not time_column and layout.columns != 1:
            raise DaqFileError(path, layout.first_data_line, f'{layout.columns} columns: say '
                               'which one is the acceleration (value_column) or that the first '
                               'is time (time_column)')
        value_index = layout.columns - 1
    else:
        value_index = value_column
        if not 0 <= value_index < layout.columns or value_index == time_index:
            raise DaqFileError(path, layout.first_data_line, f'value_column {value_column} '
                               f'not usable with {layout.columns} columns (0-based; time is 0)')
    return time_index, value_index


def scan_file(path: str | Path, *, sample_rate_hz: float | None = None, time_column: bool = False,
              value_column: int | None = None, jitter_tolerance: float = 0.01,
              clip_run_length: int = 10, block_lines: int = DEFAULT_BLOCK_LINES,
              on_bytes: Callable[[int], None] | None = None) -> ScanResult:
    """The validating first pass: counts, rate, mean, max |value|, clipping. Raises on errors."""
    layout = detect_layout(path)
    path = layout.path
    time_index, value_index = _columns(layout, time_column, value_column)
    if time_index is None and sample_rate_hz is None:
        raise DaqFileError(path, None, 'a one-column file needs the sample rate (sample_rate_hz)')
    if not 0.0 <= jitter_tolerance < 1.0:
        raise DaqFileError(path, None, f'jitter_tolerance must be in [0, 1), got {jitter_tolerance}')
    if clip_run_length < 2:
        raise DaqFileError(path, None, f'clip_run_length must be >= 2, got {clip_run_length}')

    count = blanks = 0
    total = 0.0
    first_t = last_t = None
    nominal_dt = None
    flat = _FlatRuns(clip_run_length)

    for values, numbers, block_blanks in iter_raw_blocks(layout, block_lines, on_bytes):
        blanks += block_blanks
        if not len(values):
            continue
        x = values[:, value_index]
        if time_index is not None:
            t = values[:, time_index]
            full = t if last_t is None else np.concatenate(([last_t], t))
            lines = numbers if last_t is None else np.concatenate(([numbers[0] - 1], numbers))
            dt = np.diff(full)
            back = np.flatnonzero(dt <= 0.0)
            if back.size:
                i = back[0]
                raise DaqFileError(path, int(lines[i + 1]), f'time {float(full[i + 1])!r} s is not after '
                                   f'the previous sample\'s {float(full[i])!r} s (time must increase '
                                   'strictly)')
            if nominal_dt is None and dt.size:
                nominal_dt = float(np.median(dt[:1000]))
            if nominal_dt is not None and dt.size:
                off = np.flatnonzero(np.abs(dt - nominal_dt) > jitter_tolerance * nominal_dt)
                if off.size:
                    i = off[0]
                    raise DaqFileError(path, int(lines[i + 1]), f'irregular sampling: interval '
                                       f'{dt[i]:.9g} s before time {float(full[i + 1])!r} s differs from '
                                       f'the nominal {nominal_dt:.9g} s by more than '
                                       f'{jitter_tolerance:.3g} (relative)')
            if first_t is None:
                first_t = float(t[0])
            last_t = float(t[-1])
        count += len(x)
        total += float(x.sum())
        flat.add(x, numbers)
    top, bottom = flat.finish()
    if count == 0:
        raise DaqFileError(path, None, 'no samples after the header')
    if time_index is not None:
        if count < 2:
            raise DaqFileError(path, None, 'one sample: the sample rate cannot be found from time')
        rate = (count - 1) / (last_t - first_t)
        if sample_rate_hz is not None and abs(rate - sample_rate_hz) > jitter_tolerance * sample_rate_hz:
            raise DaqFileError(path, None, f'the time column gives {rate:.6g} Hz but the sample '
                               f'rate was given as {sample_rate_hz:.6g} Hz')
    else:
        rate = float(sample_rate_hz)
        first_t, last_t = 0.0, (count - 1) / rate
    maximum, minimum = flat.maximum, flat.minimum
    result = ScanResult(layout, count, blanks, float(first_t), float(last_t), float(rate),
                        total / count, max(abs(maximum), abs(minimum)), maximum, minimum,
                        sorted(top + bottom))
    if layout.numeric_header_lines:
        lines = layout.numeric_header_lines
        result.warnings.append(DaqWarning(
            path, lines[0], f'{len(lines)} header line(s) parse as numbers (lines '
            f'{", ".join(map(str, lines[:5]))}{", ..." if len(lines) > 5 else ""}) but are not '
            f'followed by a line of the same shape; counted as header, not data (data: '
            f'{layout.columns} field(s) from line {layout.first_data_line})'))
    for runs, side, edge in ((top, 'maximum', 'upper'), (bottom, 'minimum', 'lower')):
        if runs:
            line, length, value = runs[0]
            result.warnings.append(DaqWarning(
                path, line, f'clipped samples: {len(runs)} flat run(s) of >= {clip_run_length} '
                f'identical samples at the {side} {value!r} (first: {length} samples from this '
                f'line); the {edge} end of the sensor range was probably exceeded'))
    return result


def read_file(path: str | Path, **kwargs) -> tuple[ScanResult, np.ndarray, np.ndarray]:
    """In memory: ``(scan, t_s, values in file units)``; for small files and tests."""
    scan = scan_file(path, **kwargs)
    time_index, value_index = _columns(scan.layout, kwargs.get('time_column', False),
                                       kwargs.get('value_column'))
    blocks = [v for v, _, _ in iter_raw_blocks(scan.layout,
                                               kwargs.get('block_lines', DEFAULT_BLOCK_LINES))]
    values = np.concatenate(blocks) if blocks else np.empty((0, scan.layout.columns))
    x = values[:, value_index]
    if time_index is None:
        t = np.arange(len(x)) / scan.sample_rate_hz
    else:
        t = values[:, time_index]
    return scan, t, x


def iter_values(scan: ScanResult, *, time_column: bool = False, value_column: int | None = None,
                block_lines: int = DEFAULT_BLOCK_LINES,
                on_bytes: Callable[[int], None] | None = None) -> Iterator[np.ndarray]:
    """Second pass: the acceleration values (file units), block by block."""
    _, value_index = _columns(scan.layout, time_column, value_column)
    for values, _, _ in iter_raw_blocks(scan.layout, block_lines, on_bytes):
        if len(values):
            yield values[:, value_index]


def file_size(path: str | Path) -> int:
    return os.path.getsize(path)
