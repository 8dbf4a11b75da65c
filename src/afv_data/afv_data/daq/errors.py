"""Errors and warnings of the DAQ recording import (no rclpy).

Errors (:class:`DaqFileError`, a ``ValueError``) stop the import: unparsable or
non-finite values, wrong column count, time not strictly increasing, irregular
sampling beyond the tolerance, an implausible sample rate, bad options.
Warnings (:class:`DaqWarning`) let it finish but are reported (CLI: stderr and
``--json``) and stored in the bag's custom data: clipped samples (flat runs at
the record's maximum or at its minimum, one warning per side), header lines
that parse as numbers, publication rate above the recording rate.
Every message names the file and, where there is one, the line and the value.
:class:`ImportInterrupted` is not an error of the input: SIGINT/SIGTERM stopped the
import (a ``KeyboardInterrupt``, so an uncaught one ends a script as Ctrl-C does).
"""
from __future__ import annotations

import os
from typing import TYPE_CHECKING

from afv_interfaces.errors import InputError
from afv_interfaces.executables import signal_name

if TYPE_CHECKING:  # the importer raises these errors (a cycle)
    from afv_data.daq.importer import ImportReport


class DaqError(InputError):
    """An import option or a recording is not usable."""


class DaqFileError(DaqError):
    """A problem at a place in a recording file."""

    def __init__(self, path: str | os.PathLike[str], line: int | None, problem: str) -> None:
        self.path, self.line, self.problem = str(path), line, problem
        where = f'{self.path}, line {line}' if line is not None else self.path
        super().__init__(f'{where}: {problem}')


class DaqWarning(UserWarning):
    """Something suspicious in a recording that does not stop the import."""

    def __init__(self, path: str | os.PathLike[str], line: int | None, problem: str) -> None:
        self.path, self.line, self.problem = str(path), line, problem
        where = f'{self.path}, line {line}' if line is not None else self.path
        super().__init__(f'{where}: {problem}')


class ImportInterrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM stopped an import before its end.

    ``report`` is the :class:`~afv_data.daq.importer.ImportReport` of the bag left behind
    (its metadata says ``completeness: interrupted`` with the true counts), or ``None``
    when the signal came before the bag was created (nothing written).
    """

    def __init__(self, source: str | os.PathLike[str], signal_number: int,
                 report: ImportReport | None = None) -> None:
        self.source, self.signal_number, self.report = str(source), int(signal_number), report
        self.signal_name = signal_name(signal_number)
        if report is None:
            text = (f'import of {self.source} interrupted by {self.signal_name} while the file '
                    'was being checked; no bag was written')
        else:
            text = (f'import of {self.source} interrupted by {self.signal_name}: '
                    f'{report.published_count} of {report.samples_expected} samples written to '
                    f'{report.bag}, marked completeness: interrupted; remove it and import '
                    'again for the whole recording, or use it as it is with --accept-partial '
                    '(daq replay, compare, ride --compare-with)')
        super().__init__(text)

    def __str__(self) -> str:
        return str(self.args[0])
