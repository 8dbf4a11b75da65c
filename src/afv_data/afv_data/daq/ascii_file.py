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
* Text: UTF-8 (a byte-order mark is skipped, so the first sample is kept) or
  UTF-16 with its byte-order mark (what some Windows exports write).
* Checks (errors, :class:`DaqFileError`): wrong number of fields on any line
  (each line is checked: a short line and a long one in the same block are not
  paired up), unparsable or non-finite values, values beyond ``value_limit``
  (the importer's physical or declared range), time not strictly increasing,
  an interval that differs from the nominal one by more than
  ``jitter_tolerance`` (relative), no samples. A quoted line or value is cut to
  :data:`QUOTE_LIMIT` characters. A field with a decimal comma (``0,5``) is
  named as such, and so is a file whose lines are numbers with decimal commas
  separated by semicolons or by whitespace (``0,001 0,52``: no data line is
  found, and the error says why); a comma-separated file whose first data line
  holds only integers is warned about (decimal commas would be read as separators).
* Clipping (warning, :class:`DaqWarning`): runs of at least
  ``clip_run_length`` identical samples at the maximum of the record, and,
  separately, at its minimum (a sensor or DAQ range need not be symmetric: each
  side is checked against its own extreme). One warning per side, naming the
  first run's line, its length and the value; every run is in
  :attr:`ScanResult.clipped_runs`. An all-zero record is not reported.

* Time column: given (``time_column=True``), none (``False``), or detected
  (``None``, files of two or more columns without ``value_column``): column 1 is
  time [s] when the last header line names it (``time``, ``t``, ``time_s``,
  ``time [s]``, ``Time (s)``, with or without ``#``; a name in other units such
  as ``time_ms`` is refused), or else when it is strictly increasing with a
  uniform step (within ``jitter_tolerance``) over the whole file; otherwise the
  file is refused as before ("say which one is the acceleration"), saying why
  column 1 is not time. :attr:`ScanResult.time_column_note` says which rule took it.

Reading: a fast path and a careful one, with the same result and the same errors.
The data lines are read in binary chunks of about :data:`FAST_BLOCK_BYTES`, cut at
line ends, and each chunk is parsed by pyarrow's C CSV parser (``pyarrow.csv``,
in a few worker threads: it releases the GIL) with the column types given (no
inference), quoting off, blank lines kept as rows. A chunk is taken from the fast
parser only if every field is a finite number (the row count is then the line
count, so line numbers stay exact); any other chunk (a blank line, a bad field,
a wrong field count, a non-finite value, two spaces between fields, ...) is
decoded and parsed again by the careful line-by-line reader
(:func:`_parse_block`, ``numpy.loadtxt`` per block and per line), which either
reads it (blank lines, irregular whitespace) or raises the error naming the
line. Files the fast parser cannot read the same way (UTF-16, whitespace other than
one space or one tab between the fields of the first data line) and installations
without pyarrow use the careful reader throughout.

:func:`scan_file` makes the first, validating pass (bounded memory; ``on_values``
receives each block of acceleration values, e.g. to keep them for a second pass);
:func:`iter_values` yields the values block by block from the file again.
"""
from __future__ import annotations

import collections
import io
import itertools
import math
import os
import re
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from afv_data.daq.errors import DaqFileError, DaqWarning
from afv_data.daq.options import DEFAULT_BLOCK_LINES

QUOTE_LIMIT = 80            # characters of a line or value quoted in a message
#: bytes of text per chunk of the fast parser (a chunk ends at a line end)
FAST_BLOCK_BYTES = 1 << 20
#: chunks parsed at the same time (worker threads); each holds about 3x its bytes
FAST_WORKERS = max(1, min(2, os.cpu_count() or 1))

_INTEGER = re.compile(r'[+-]?\d+')
_UTF8_BOM = b'\xef\xbb\xbf'
# a header's first column named as time, e.g. `# time_s ...`, `t,a`, `Time (s);...`, `"time"`
_TIME_NAME = re.compile(r'#?\s*(["\']?)((?:time|t)(?:_([^\W_]+)|\s*[\[(]\s*([^\])]*?)\s*[\])])?)'
                        r'\1(?=$|[\s,;])', re.IGNORECASE)
_SECONDS = frozenset({'s', 'sec', 'secs', 'second', 'seconds'})
_OTHER_TIME_UNITS = frozenset({'ms', 'msec', 'us', 'usec', '\u00b5s', '\u03bcs', 'ns', 'min',
                               'h', 'hr', 'hours'})


def cut(text: str, limit: int = QUOTE_LIMIT) -> str:
    """``text`` (stripped), cut to ``limit`` characters with an ellipsis and its length."""
    text = text.strip()
    if len(text) <= limit:
        return text
    return f'{text[:limit]}... ({len(text)} characters)'


def quote(text: str, limit: int = QUOTE_LIMIT) -> str:
    """``repr`` of ``text`` (stripped), cut to ``limit`` characters with an ellipsis."""
    text = text.strip()
    if len(text) <= limit:
        return repr(text)
    return f'{text[:limit]!r}... ({len(text)} characters)'


@dataclass
class FileLayout:
    """What the first lines of a file say about it."""

    path: Path
    header_lines: int
    separator: str | None          # None: whitespace
    columns: int
    first_data_line: int           # 1-based
    numeric_header_lines: tuple[int, ...] = ()   # header lines that parse as numbers (1-based)
    encoding: str = 'utf-8-sig'    # 'utf-8-sig' (a BOM is skipped) or 'utf-16' (with its BOM)
    integer_fields: bool = False   # the first data line is comma-separated integers only
    header_line: int | None = None     # the last non-blank header line (1-based), if any
    header_text: str = ''              # ... and its text (stripped)
    data_offset: int | None = None     # byte offset of line first_data_line (None: no fast path)
    fast_delimiter: str | None = None  # one-character delimiter for the fast parser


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
    time_column: bool = False      # column 1 is time (given or detected)
    time_column_note: str | None = None   # why column 1 was taken as time when detected
    value_column: int = 0          # 0-based column read as the acceleration
    value_column_note: str = ''    # why that one (given, the only one, the last by default)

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


def _encoding(path: Path) -> str:
    """UTF-16 if the file starts with its byte-order mark, else UTF-8 (BOM skipped)."""
    with path.open('rb') as f:
        head = f.read(2)
    return 'utf-16' if head in (b'\xff\xfe', b'\xfe\xff') else 'utf-8-sig'


def _decimal_comma(text: str) -> bool:
    """``text`` is a number written with a decimal comma (``-0,25``, ``1,5e-3``)."""
    if text.count(',') != 1:
        return False
    try:
        float(text.replace(',', '.'))
    except ValueError:
        return False
    return True


def _decimal_commas(fields: list[str]) -> bool:
    """Every field is a number, and some of them are written with a decimal comma."""
    return any(',' in t for t in fields) and all(
        _decimal_comma(t) or _all_numbers([t]) for t in fields)


def _all_numbers(fields: list[str]) -> bool:
    """Every field parses as a float (nan and inf included: they are data, then an error)."""
    try:
        for text in fields:
            float(text)
    except ValueError:
        return False
    return bool(fields)


@dataclass
class _FirstData:
    """What the search for the first data line found (rule: module docstring)."""

    line: int | None = None                   # 1-based; None: no data line (yet)
    separator: str | None = None
    columns: int = 0
    text: str = ''
    header: tuple[int, str] | None = None     # the non-blank line before it
    numeric_headers: list[int] = field(default_factory=list)
    integers: bool = False                    # comma-separated integers only
    comma_line: int | None = None             # first line that would be numbers with points


def _find_first_data(lines: Iterable[str], max_header_lines: int) -> _FirstData:
    """Walk ``lines`` until the first data line is confirmed (or the header limit is hit)."""
    found = _FirstData()
    previous: tuple[int, str] | None = None
    for number, line in enumerate(lines, start=1):
        if not line.strip():
            if found.line is None and number > max_header_lines:
                break
            continue
        separator = _separator(line)
        fields = _split(line, separator)
        if found.line is not None:
            if (separator, len(fields)) == (found.separator, found.columns):
                break                    # the candidate is followed by a line of its shape
            found.numeric_headers.append(found.line)
            found.line = None
        if number > max_header_lines:
            break
        if _all_numbers(fields):
            found.line, found.separator, found.columns = number, separator, len(fields)
            found.text, found.header = line, previous
            found.integers = separator == ',' and all(_INTEGER.fullmatch(t) for t in fields)
        elif found.comma_line is None and (_decimal_commas(fields) or _decimal_commas(
                line.split())):     # `0,5;1,2`, and `0,5 1,2` (split at the commas above)
            found.comma_line = number
        previous = (number, line.strip())
    return found


def _no_data_line(path: Path, comma_line: int | None) -> DaqFileError:
    hint = ''
    if comma_line is not None:
        hint = (f'; line {comma_line} has numbers with decimal commas (such as 0,5): this '
                'importer needs decimal points (0.5), convert the file first')
    return DaqFileError(path, None, 'no numeric data line found (only header or blank lines; a '
                        'data line has a number in every field, separated by semicolons, '
                        f'commas or whitespace){hint}')


def detect_layout(path: str | Path, max_header_lines: int = 10_000) -> FileLayout:
    """Find the header lines, the separator and the column count (rule: module docstring)."""
    path = Path(path)
    if not path.exists():
        raise DaqFileError(path, None, 'file does not exist')
    encoding = _encoding(path)
    with path.open('r', encoding=encoding, errors='replace') as f:
        found = _find_first_data(f, max_header_lines)
    if found.line is None:
        raise _no_data_line(path, found.comma_line)
    layout = FileLayout(path, found.line - 1, found.separator, found.columns, found.line,
                        tuple(found.numeric_headers), encoding, found.integers)
    if found.header is not None:
        layout.header_line, layout.header_text = found.header
    if encoding == 'utf-8-sig':
        layout.fast_delimiter = _fast_delimiter(found.separator, found.columns, found.text)
        if layout.fast_delimiter is not None:
            layout.data_offset = _data_offset(path, layout.header_lines)
    return layout


def _fast_delimiter(separator: str | None, columns: int, first_line: str) -> str | None:
    """The one character the fast parser splits fields on, or None (careful reader only).

    Commas and semicolons are themselves; a one-column file needs none (a comma, which
    no number holds); whitespace must be one space or one tab, as on the first data line
    (the careful reader takes any run of whitespace).
    """
    if separator is not None:
        return separator
    if columns == 1:
        return ','
    raw = first_line.rstrip('\r\n')
    fields = raw.split()
    for delimiter in (' ', '\t'):
        if raw == delimiter.join(fields):
            return delimiter
    return None


_LINE_END = re.compile(rb'\r\n|\r|\n')     # text mode's line ends, in this order


def _data_offset(path: Path, header_lines: int) -> int:
    """Byte offset of the line after ``header_lines`` lines (and a UTF-8 BOM).

    Lines end as in text mode, where the header was counted: LF, CRLF or a lone CR.
    """
    with path.open('rb') as f:
        data = f.read(1 << 16)
        start = len(_UTF8_BOM) if data.startswith(_UTF8_BOM) else 0
        position, lines = start, 0
        while lines < header_lines:
            match = _LINE_END.search(data, position)
            if match is not None and (match.end() < len(data) or match.group() == b'\n'):
                position, lines = match.end(), lines + 1
                continue
            more = f.read(1 << 16)          # a line end not seen, or a CR that may be a CRLF
            if not more:
                return match.end() if match is not None else len(data)
            data += more
        return position


def _parse_lines(lines: list[str], separator: str | None, columns: int) -> np.ndarray:
    """(n, columns) floats; raises ValueError if a line has another field count or a bad field.

    ``numpy.loadtxt`` checks every line's field count (joining the tokens of a block
    and reshaping would pair a short line with a long one) and is the faster parser.
    """
    if not lines:
        return np.empty((0, columns))
    values = np.loadtxt(lines, dtype=float, delimiter=separator, comments=None, ndmin=2,
                        quotechar=None)
    if values.shape != (len(lines), columns):
        raise ValueError(f'shape {values.shape}')
    return values


def _parses(text: str) -> bool:
    """``text`` is one number for the block parser (``numpy.loadtxt``)."""
    if not text.strip():
        return False            # (loadtxt would also warn that it found no data)
    try:
        _parse_lines([text], None, 1)
    except ValueError:
        return False
    return True


def _bad_line(path: Path, number: int, line: str, layout: FileLayout) -> DaqFileError:
    """The error for a line that does not parse as ``layout`` says it should."""
    fields = _split(line, layout.separator)
    if len(fields) != layout.columns:
        return DaqFileError(path, number, f'{len(fields)} fields, expected {layout.columns} (as '
                            f'on line {layout.first_data_line}): {quote(line)}')
    for column, text_value in enumerate(fields, start=1):
        if not _parses(text_value):
            hint = ''
            if _decimal_comma(text_value):
                hint = ' (a decimal comma? numbers need a decimal point: 0.5, not 0,5)'
            return DaqFileError(path, number, f'column {column}: {quote(text_value)} is not a '
                                f'number{hint}')
    return DaqFileError(path, number, f'cannot be parsed: {quote(line)}')   # pragma: no cover


def _parse_block(path: Path, lines: list[str], first_line: int, layout: FileLayout,
                 ) -> tuple[np.ndarray, np.ndarray, int]:
    """Parse ``lines`` into an (n, columns) array; returns (values, line numbers, blanks)."""
    numbers = np.arange(first_line, first_line + len(lines))
    keep = np.fromiter((bool(line.strip()) for line in lines), dtype=bool, count=len(lines))
    blanks = int(len(lines) - keep.sum())
    if blanks:
        lines = list(itertools.compress(lines, keep))
        numbers = numbers[keep]
    try:
        values = _parse_lines(lines, layout.separator, layout.columns)
    except ValueError:   # slow path: find the first bad line and say what is wrong with it
        for line, number in zip(lines, numbers, strict=True):
            try:
                _parse_lines([line], layout.separator, layout.columns)
            except ValueError:
                raise _bad_line(path, int(number), line, layout) from None
        raise DaqFileError(path, int(numbers[0]),  # pragma: no cover
                           'block could not be parsed') from None
    bad = ~np.isfinite(values)
    if bad.any():
        row, column = np.argwhere(bad)[0]
        text_value = _split(lines[row], layout.separator)[column]
        raise DaqFileError(path, int(numbers[row]), f'column {column + 1}: non-finite value '
                           f'{cut(text_value)} (expected a finite number)')
    return values, numbers, blanks


def line_text(layout: FileLayout, number: int) -> str:
    """The text of line ``number`` (1-based) of the file, for error messages."""
    with layout.path.open('r', encoding=layout.encoding, errors='replace') as f:
        return next(itertools.islice(f, number - 1, None), '')


def _arrow():
    """``(pyarrow, pyarrow.csv)``, or None where pyarrow is not installed."""
    try:
        import pyarrow
        import pyarrow.csv
    except ImportError:        # pragma: no cover - pyarrow is in requirements.txt
        return None
    return pyarrow, pyarrow.csv


def _fast_parse(chunk: bytes | memoryview, layout: FileLayout) -> list[np.ndarray] | None:
    """``chunk`` (whole lines) parsed by pyarrow: one float array per column, one row per line.

    None unless every field is a finite number (the careful reader then takes the chunk).
    """
    if bytes(chunk[:3]) == _UTF8_BOM:
        return None            # pyarrow would drop it; the careful reader names it
    pa, csv = _arrow()
    names = [f'c{i}' for i in range(layout.columns)]
    try:
        table = csv.read_csv(
            pa.py_buffer(chunk),
            read_options=csv.ReadOptions(column_names=names, use_threads=False,
                                         block_size=len(chunk) + 1),
            parse_options=csv.ParseOptions(delimiter=layout.fast_delimiter, quote_char=False,
                                           double_quote=False, escape_char=False,
                                           newlines_in_values=False, ignore_empty_lines=False),
            convert_options=csv.ConvertOptions(column_types={n: pa.float64() for n in names},
                                               null_values=[], strings_can_be_null=False))
    except (pa.ArrowException, ValueError):
        return None
    columns = []
    for i in range(layout.columns):
        column = table.column(i)
        if column.null_count:
            return None
        # the parser's own buffer when it is one piece (block_size above: it is)
        values = (column.chunk(0).to_numpy(zero_copy_only=True) if column.num_chunks == 1
                  else column.to_numpy())
        if not math.isfinite(float(np.sum(values))):    # nan/inf (or an overflowing sum)
            return None
        columns.append(values)
    return columns


def _chunks(layout: FileLayout, block_bytes: int) -> Iterator[bytes | memoryview]:
    """The data lines in chunks of about ``block_bytes``, each ending at a line end."""
    with layout.path.open('rb') as f:
        f.seek(layout.data_offset)
        while True:
            data = f.read(block_bytes)
            if not data:
                return
            end = data.rfind(b'\n') + 1
            while not end:
                if len(data) > 1:        # no line feed: a lone CR ends a line too (text mode)
                    end = data.rfind(b'\r', 0, len(data) - 1) + 1
                if end:
                    break
                more = f.read(block_bytes)      # a line longer than the chunk: read on
                if not more:
                    end = len(data)             # the last line, without a line end
                    break
                data += more
                end = data.rfind(b'\n') + 1
            if end < len(data):
                f.seek(end - len(data), os.SEEK_CUR)    # the partial line starts the next one
            yield memoryview(data)[:end] if end < len(data) else data


# one array per column, the line numbers (an array, or a range: no blank lines), blank lines
Block = tuple[list[np.ndarray], np.ndarray | range, int]


def _careful_block(layout: FileLayout, lines: list[str], first: int) -> Block:
    values, numbers, blanks = _parse_block(layout.path, lines, first, layout)
    return [values[:, i] for i in range(layout.columns)], numbers, blanks


def _careful_chunk(layout: FileLayout, chunk: bytes | memoryview, first: int, block_lines: int,
                   ) -> Iterator[tuple[Block, int]]:
    """A chunk through the careful reader: ``(block, lines)`` pairs."""
    # cut at ASCII line ends, so no UTF-8 sequence is split; newline=None: the line ends
    # of text mode (\n, \r\n, \r), so line numbers match the careful reader's
    lines = list(io.StringIO(str(chunk, 'utf-8', 'replace'), newline=None))
    for i in range(0, len(lines), block_lines):
        part = lines[i:i + block_lines]
        yield _careful_block(layout, part, first + i), len(part)


def _iter_fast(layout: FileLayout, block_lines: int, on_bytes: Callable[[int], None] | None,
               block_bytes: int) -> Iterator[Block]:
    """The fast path of :func:`_iter_blocks` (module docstring)."""
    if on_bytes:
        on_bytes(layout.data_offset)
    first = layout.header_lines + 1
    pending: collections.deque = collections.deque()
    chunks = _chunks(layout, block_bytes)
    with ThreadPoolExecutor(FAST_WORKERS, thread_name_prefix='afv-daq-parse') as pool:
        try:
            for chunk in itertools.islice(chunks, FAST_WORKERS + 1):
                pending.append((chunk, pool.submit(_fast_parse, chunk, layout)))
            while pending:
                chunk, parsed = pending.popleft()
                columns = parsed.result()
                for more in itertools.islice(chunks, 1):
                    pending.append((more, pool.submit(_fast_parse, more, layout)))
                if on_bytes:
                    on_bytes(len(chunk))
                if columns is None:
                    for block, lines in _careful_chunk(layout, chunk, first, block_lines):
                        yield block
                        first += lines
                    continue
                rows = len(columns[0])
                for i in range(0, rows, block_lines):
                    n = min(block_lines, rows - i)
                    yield [c[i:i + n] for c in columns], range(first, first + n), 0
                    first += n
        finally:
            for _, parsed in pending:
                parsed.cancel()
            chunks.close()


def iter_raw_blocks(layout: FileLayout, block_lines: int = DEFAULT_BLOCK_LINES,
                    on_bytes: Callable[[int], None] | None = None,
                    block_bytes: int = FAST_BLOCK_BYTES,
                    ) -> Iterator[tuple[np.ndarray, np.ndarray, int]]:
    """Yield ``(values (n, columns), line numbers, blank lines)`` blocks of the data lines.

    At most ``block_lines`` lines per block; the fast parser reads ``block_bytes`` at a
    time where it can (module docstring), the careful reader otherwise.
    """
    for columns, numbers, blanks in _iter_blocks(layout, block_lines, on_bytes, block_bytes):
        yield np.column_stack(columns), np.asarray(numbers), blanks


def _iter_blocks(layout: FileLayout, block_lines: int = DEFAULT_BLOCK_LINES,
                 on_bytes: Callable[[int], None] | None = None,
                 block_bytes: int = FAST_BLOCK_BYTES) -> Iterator[Block]:
    """:func:`iter_raw_blocks` with the values as one array per column (no copy)."""
    if layout.data_offset is not None and layout.fast_delimiter and _arrow() is not None:
        yield from _iter_fast(layout, block_lines, on_bytes, block_bytes)
        return
    path = layout.path
    with path.open('r', encoding=layout.encoding, errors='replace') as f:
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
            yield _careful_block(layout, lines, first)
            first += len(lines)


def _run_length(x: np.ndarray, forward: bool) -> int:
    """Length of the run of samples equal to ``x[0]`` (``forward``) or to ``x[-1]``."""
    n, value, k = len(x), (x[0] if forward else x[-1]), 64
    while True:                         # a short look first: most runs are short
        part = x[:k] if forward else x[max(0, n - k):][::-1]
        other = part != value
        i = int(np.argmax(other))
        if other[i]:
            return i
        if k >= n:
            return n
        k *= 16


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

    def add(self, x: np.ndarray, numbers: np.ndarray | range, high: float | None = None,
            low: float | None = None) -> None:
        """Feed the next block ``x`` (its ``numbers``; ``high``/``low``: its max/min if known).

        Only a run at the block's maximum or minimum can be at the record's (any other
        value is inside the range already), so those values are searched for, not every
        run of the block.
        """
        n = len(x)
        high = float(np.max(x)) if high is None else high
        low = float(np.min(x)) if low is None else low
        if high > self.maximum or low < self.minimum:
            self.maximum, self.minimum = max(self.maximum, high), min(self.minimum, low)
            self.runs = [r for r in self.runs if self._extreme(r[2])]
        first = float(x[0])
        lead = _run_length(x, forward=True)             # the run of the first sample
        if self.value is not None and first == self.value:
            self.length += lead                         # the open run goes on
        else:
            self._close()
            self.value, self.length, self.line = first, lead, int(numbers[0])
        if lead == n:
            return
        self._close()
        tail = n - _run_length(x, forward=False)        # start of the run of the last sample
        middle = x[lead:tail]
        for value in {high, low}:
            if not self._extreme(value):
                continue
            at = np.flatnonzero(middle == value)
            if len(at) < self.min_length:
                continue
            breaks = np.flatnonzero(np.diff(at) != 1) + 1
            starts = at[np.concatenate(([0], breaks))]
            lengths = np.diff(np.concatenate(([0], breaks, [len(at)])))
            for start, length in zip(starts[lengths >= self.min_length],
                                     lengths[lengths >= self.min_length], strict=True):
                self.runs.append((int(numbers[lead + start]), int(length), value))
        self.value, self.length, self.line = float(x[-1]), n - tail, int(numbers[tail])

    def finish(self) -> tuple[list[tuple[int, int, float]], list[tuple[int, int, float]]]:
        """(runs at the maximum, runs at the minimum); a constant record counts once."""
        self._close()
        if self.maximum == self.minimum == 0.0:
            return [], []
        top = [r for r in self.runs if r[2] == self.maximum]
        bottom = [r for r in self.runs if r[2] == self.minimum and self.minimum != self.maximum]
        return top, bottom


def _comma_hint(layout: FileLayout) -> str:
    if not layout.integer_fields:
        return ''
    return (f'; line {layout.first_data_line} holds only comma-separated integers: if the file '
            'uses decimal commas (0,25 for 0.25), convert them to decimal points first')


@dataclass(frozen=True)
class ValueLimit:
    """Largest credible ``|value|`` of the acceleration column, in the file's units."""

    max_abs: float
    what: str          # e.g. "any accelerometer's range (2e+06 m/s^2)", for the message


def header_time_name(layout: FileLayout) -> str | None:
    """Column 1's name when the last header line names it as time in seconds, else None.

    ``time``, ``t``, ``time_s``, ``time [s]``, ``Time (s)`` (any case, with or without
    ``#`` or quotes), followed by a separator or the end of the line. A time name in
    other units (``time_ms``, ``t [us]``) is an error: the importer reads seconds.
    """
    if layout.columns < 2 or not layout.header_text:
        return None
    match = _TIME_NAME.match(layout.header_text)
    if match is None:
        return None
    name, unit = match.group(2), (match.group(3) or match.group(4) or '').lower()
    if not unit or unit in _SECONDS:
        return name
    if unit in _OTHER_TIME_UNITS:
        raise DaqFileError(layout.path, layout.header_line, f'the header names column 1 '
                           f'{quote(name)}, time in {unit}; the time column must be in seconds: '
                           'convert it, or give the acceleration column and the sample rate '
                           '(value_column and sample_rate_hz; afv-ride daq import --value-column '
                           'N --sample-rate-hz HZ)')
    return None


def _time_rule(layout: FileLayout, time_column: bool | None,
               value_column: int | None) -> tuple[bool, str | None, bool]:
    """``(time column?, note, decided by the data)`` for ``time_column`` True/False/None."""
    if time_column is not None:
        return bool(time_column), None, False
    if value_column is not None or layout.columns < 2:
        return False, None, False
    name = header_time_name(layout)
    if name is not None:
        return True, (f'column 1 is time [s]: the header (line {layout.header_line}) names it '
                      f'{quote(name)}'), False
    if layout.integer_fields:     # decimal commas read as integer columns: refused as before
        return False, None, False
    return True, None, True


def _not_time(layout: FileLayout, line: int | None, problem: str) -> DaqFileError:
    """The refusal of a file of several columns whose column 1 turned out not to be time."""
    where = f'line {line}: ' if line is not None else ''
    return DaqFileError(layout.path, layout.first_data_line, f'{layout.columns} columns: say '
                        'which one is the acceleration (value_column) or that the first is time '
                        f'(time_column); column 1 is not a time column ({where}{problem})'
                        f'{_comma_hint(layout)}')


def _columns(layout: FileLayout, time_column: bool,
             value_column: int | None) -> tuple[int | None, int]:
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
                               f'is time (time_column){_comma_hint(layout)}')
        value_index = layout.columns - 1
    else:
        value_index = value_column
        if not 0 <= value_index < layout.columns or value_index == time_index:
            raise DaqFileError(path, layout.first_data_line, f'value_column {value_column} '
                               f'not usable with {layout.columns} columns (0-based; time is 0)')
    return time_index, value_index


def _ordinal(index: int) -> str:
    """The 0-based ``index`` as an ordinal word: 0 -> '1st', 2 -> '3rd', 10 -> '11th'."""
    n = index + 1
    suffix = 'th' if 10 <= n % 100 <= 20 else {1: 'st', 2: 'nd', 3: 'rd'}.get(n % 10, 'th')
    return f'{n}{suffix}'


def value_column_note(layout: FileLayout, time_index: int | None, value_index: int,
                      given: bool) -> str:
    """Why column ``value_index`` (0-based) is the acceleration, with its header name if any.

    E.g. ``0-based: the 3rd and last column, the acceleration when value_column is not
    given; the 1st is time; the 2nd is not read`` (ordinals: no doubt about the base). The
    import says it (stderr, bag) when the file has more columns than time and acceleration,
    where the choice is not obvious.
    """
    if layout.columns == 1:
        return 'the only column'
    last = ' and last' if value_index == layout.columns - 1 else ''
    why = ('given (value_column)' if given
           else 'the acceleration when value_column is not given')
    parts = [f'0-based: the {_ordinal(value_index)}{last} column, {why}']
    header = _split(layout.header_text.lstrip('#'), layout.separator) if layout.header_text else []
    if len(header) == layout.columns and header[value_index]:
        parts.append(f'named {quote(header[value_index])} in the header')
    if time_index is not None:
        parts.append(f'the {_ordinal(time_index)} is time')
    others = [_ordinal(i) for i in range(layout.columns) if i not in (time_index, value_index)]
    if others:
        parts.append(f'the {", ".join(others)} {"is" if len(others) == 1 else "are"} not read')
    return '; '.join(parts)


def _regular(t: np.ndarray, last_t: float | None, nominal_dt: float | None,
             tolerance: float) -> bool:
    """Every interval of ``t`` (and from ``last_t``) is within ``tolerance`` of ``nominal_dt``.

    One pass for the common case; it implies strictly increasing time (``tolerance`` < 1).
    """
    if nominal_dt is None or not nominal_dt > 0.0:
        return False
    limit = tolerance * nominal_dt
    if last_t is not None and not abs(float(t[0]) - last_t - nominal_dt) <= limit:
        return False
    if len(t) < 2:
        return True
    deviation = np.diff(t)
    deviation -= nominal_dt
    return bool(np.max(np.abs(deviation, out=deviation)) <= limit)


def _check_scan_options(path: Path, time_index: int | None, sample_rate_hz: float | None,
                        jitter_tolerance: float, clip_run_length: int) -> None:
    if time_index is None and sample_rate_hz is None:
        raise DaqFileError(path, None, 'a one-column file needs the sample rate (sample_rate_hz)')
    if not 0.0 <= jitter_tolerance < 1.0:
        raise DaqFileError(path, None,
                           f'jitter_tolerance must be in [0, 1), got {jitter_tolerance}')
    if clip_run_length < 2:
        raise DaqFileError(path, None, f'clip_run_length must be >= 2, got {clip_run_length}')


class _Pass:
    """The running checks and sums of :func:`scan_file`, fed block by block."""

    def __init__(self, layout: FileLayout, time_index: int | None, value_index: int,
                 by_data: bool, jitter_tolerance: float, value_limit: ValueLimit | None,
                 clip_run_length: int) -> None:
        self.layout, self.time_index, self.value_index = layout, time_index, value_index
        self.by_data = by_data          # column 1 is time only if the data say so
        self.jitter_tolerance, self.value_limit = jitter_tolerance, value_limit
        self.count = self.blanks = 0
        self.total = 0.0
        self.first_t: float | None = None
        self.last_t: float | None = None
        self.nominal_dt: float | None = None
        self.flat = _FlatRuns(clip_run_length)

    def add(self, columns: list[np.ndarray], numbers: np.ndarray | range,
            blanks: int) -> np.ndarray | None:
        """Check and count one block; its acceleration values, or None (blank lines only)."""
        self.blanks += blanks
        if not len(numbers):
            return None
        x = columns[self.value_index]
        if self.time_index is not None:
            self._add_time(columns[self.time_index], numbers)
        high, low = float(np.max(x)), float(np.min(x))
        if self.value_limit is not None and max(high, -low) > self.value_limit.max_abs:
            self._check_limit(x, numbers)
        self.count += len(x)
        self.total += float(x.sum())
        self.flat.add(x, numbers, high, low)
        return x

    def _time_error(self, line: int | None, problem: str) -> DaqFileError:
        if self.by_data:
            return _not_time(self.layout, line, problem)
        return DaqFileError(self.layout.path, line, problem)

    def _add_time(self, t: np.ndarray, numbers: np.ndarray | range) -> None:
        if not _regular(t, self.last_t, self.nominal_dt, self.jitter_tolerance):
            self._check_intervals(t, numbers)
        if self.first_t is None:
            self.first_t = float(t[0])
        self.last_t = float(t[-1])

    def _check_intervals(self, t: np.ndarray, numbers: np.ndarray | range) -> None:
        """Something to report, or the first block: the checks one by one, as they read."""
        last_t = self.last_t
        full = t if last_t is None else np.concatenate(([last_t], t))
        lines = numbers if last_t is None else np.concatenate(([numbers[0] - 1], numbers))
        dt = np.diff(full)
        back = np.flatnonzero(dt <= 0.0)
        if back.size:
            i = back[0]
            raise self._time_error(int(lines[i + 1]), f'time {float(full[i + 1])!r} s is not '
                                   f'after the previous sample\'s {float(full[i])!r} s (time '
                                   'must increase strictly)')
        if self.nominal_dt is None and dt.size:
            self.nominal_dt = float(np.median(dt[:1000]))
        nominal_dt, tolerance = self.nominal_dt, self.jitter_tolerance
        if nominal_dt is not None and dt.size:
            off = np.flatnonzero(np.abs(dt - nominal_dt) > tolerance * nominal_dt)
            if off.size:
                i = off[0]
                raise self._time_error(int(lines[i + 1]), f'irregular sampling: interval '
                                       f'{dt[i]:.9g} s before time {float(full[i + 1])!r} s '
                                       f'differs from the nominal {nominal_dt:.9g} s by more '
                                       f'than {tolerance:.3g} (relative)')

    def _check_limit(self, x: np.ndarray, numbers: np.ndarray | range) -> None:
        limit, layout, column = self.value_limit, self.layout, self.value_index
        over = np.flatnonzero(np.abs(x) > limit.max_abs)
        if over.size:
            number = int(numbers[over[0]])
            text = _split(line_text(layout, number), layout.separator)[column]
            raise DaqFileError(layout.path, number, f'column {column + 1}: {quote(text)} is '
                               f'beyond {limit.what}; expected |value| <= '
                               f'{limit.max_abs:.6g} in the file\'s units (wrong '
                               'units, or a corrupt line?)')

    def timing(self, sample_rate_hz: float | None,
               time_note: str | None) -> tuple[float, float, float, str | None]:
        """``(first time, last time, sample rate, time column note)`` of the whole record."""
        if self.time_index is None:
            rate = float(sample_rate_hz)
            return 0.0, (self.count - 1) / rate, rate, time_note
        count, by_data = self.count, self.by_data
        if by_data and count < 3:
            raise _not_time(self.layout, None, f'{count} sample(s): too few to tell')
        if count < 2:
            raise DaqFileError(self.layout.path, None,
                               'one sample: the sample rate cannot be found from time')
        rate = (count - 1) / (self.last_t - self.first_t)
        if (sample_rate_hz is not None
                and abs(rate - sample_rate_hz) > self.jitter_tolerance * sample_rate_hz):
            if by_data:
                raise _not_time(self.layout, None, f'its step gives {rate:.6g} Hz, not the given '
                                f'sample rate {sample_rate_hz:.6g} Hz')
            raise DaqFileError(self.layout.path, None, f'the time column gives {rate:.6g} Hz but '
                               f'the sample rate was given as {sample_rate_hz:.6g} Hz')
        if by_data:
            time_note = (f'column 1 is time [s]: strictly increasing with a uniform step of '
                         f'{1.0 / rate:.6g} s ({rate:.6g} Hz) over all {count} samples')
        return self.first_t, self.last_t, rate, time_note


def _layout_warnings(layout: FileLayout) -> list[DaqWarning]:
    """Numeric header lines, and integer fields that may be decimal commas."""
    found = []
    if layout.numeric_header_lines:
        lines = layout.numeric_header_lines
        found.append(DaqWarning(
            layout.path, lines[0], f'{len(lines)} header line(s) parse as numbers (lines '
            f'{", ".join(map(str, lines[:5]))}{", ..." if len(lines) > 5 else ""}) but are not '
            f'followed by a line of the same shape; counted as header, not data (data: '
            f'{layout.columns} field(s) from line {layout.first_data_line})'))
    if layout.integer_fields:
        found.append(DaqWarning(
            layout.path, layout.first_data_line, 'every field is an integer, separated by '
            'commas: if the file uses decimal commas (0,25 for 0.25), its values are misread; '
            'convert them to decimal points'))
    return found


def _clipping_warnings(path: Path, top: list[tuple[int, int, float]],
                       bottom: list[tuple[int, int, float]],
                       clip_run_length: int) -> list[DaqWarning]:
    """One warning per side (maximum, minimum) with flat runs, naming the first run."""
    found = []
    for runs, side, edge in ((top, 'maximum', 'upper'), (bottom, 'minimum', 'lower')):
        if runs:
            line, length, value = runs[0]
            found.append(DaqWarning(
                path, line, f'clipped samples: {len(runs)} flat run(s) of >= {clip_run_length} '
                f'identical samples at the {side} {value!r} (first: {length} samples from this '
                f'line); the {edge} end of the sensor range was probably exceeded'))
    return found


def scan_file(path: str | Path, *, sample_rate_hz: float | None = None,
              time_column: bool | None = False, value_column: int | None = None,
              jitter_tolerance: float = 0.01, clip_run_length: int = 10,
              block_lines: int = DEFAULT_BLOCK_LINES,
              on_bytes: Callable[[int], None] | None = None,
              value_limit: ValueLimit | None = None,
              on_values: Callable[[np.ndarray], None] | None = None,
              block_bytes: int = FAST_BLOCK_BYTES) -> ScanResult:
    """The validating first pass: counts, rate, mean, max |value|, clipping. Raises on errors.

    ``time_column``: True, False, or None to detect it (module docstring).
    ``value_limit``: an acceleration beyond it is an error naming file, line and value.
    ``on_values``: called with each block of acceleration values (file units), in order,
    once the block has passed the checks.
    """
    layout = detect_layout(path)
    path = layout.path
    time_column, time_note, by_data = _time_rule(layout, time_column, value_column)
    time_index, value_index = _columns(layout, time_column, value_column)
    _check_scan_options(path, time_index, sample_rate_hz, jitter_tolerance, clip_run_length)
    scan = _Pass(layout, time_index, value_index, by_data, jitter_tolerance, value_limit,
                 clip_run_length)
    for block in _iter_blocks(layout, block_lines, on_bytes, block_bytes):
        x = scan.add(*block)
        if x is not None and on_values is not None:
            on_values(x)
    top, bottom = scan.flat.finish()
    if scan.count == 0:
        raise DaqFileError(path, None, 'no samples after the header')
    first_t, last_t, rate, time_note = scan.timing(sample_rate_hz, time_note)
    maximum, minimum = scan.flat.maximum, scan.flat.minimum
    result = ScanResult(layout, scan.count, scan.blanks, float(first_t), float(last_t),
                        float(rate), scan.total / scan.count, max(abs(maximum), abs(minimum)),
                        maximum, minimum, sorted(top + bottom),
                        time_column=time_index is not None, time_column_note=time_note,
                        value_column=value_index,
                        value_column_note=value_column_note(layout, time_index, value_index,
                                                            value_column is not None))
    result.warnings += _layout_warnings(layout)
    result.warnings += _clipping_warnings(path, top, bottom, clip_run_length)
    return result


def read_file(path: str | Path, **kwargs) -> tuple[ScanResult, np.ndarray, np.ndarray]:
    """In memory: ``(scan, t_s, values in file units)``; for small files and tests."""
    scan = scan_file(path, **kwargs)
    time_index, value_index = _columns(scan.layout, scan.time_column, kwargs.get('value_column'))
    blocks = [c for c, _, _ in _iter_blocks(scan.layout,
                                            kwargs.get('block_lines', DEFAULT_BLOCK_LINES),
                                            block_bytes=kwargs.get('block_bytes',
                                                                   FAST_BLOCK_BYTES))]
    x = np.concatenate([c[value_index] for c in blocks])
    if time_index is None:
        t = np.arange(len(x)) / scan.sample_rate_hz
    else:
        t = np.concatenate([c[time_index] for c in blocks])
    return scan, t, x


def iter_values(scan: ScanResult, *, time_column: bool | None = None,
                value_column: int | None = None, block_lines: int = DEFAULT_BLOCK_LINES,
                on_bytes: Callable[[int], None] | None = None) -> Iterator[np.ndarray]:
    """The acceleration values (file units) read again, block by block.

    ``time_column`` None: as the scan found it.
    """
    time_column = scan.time_column if time_column is None else time_column
    _, value_index = _columns(scan.layout, time_column, value_column)
    for columns, numbers, _ in _iter_blocks(scan.layout, block_lines, on_bytes):
        if len(numbers):
            yield columns[value_index]
