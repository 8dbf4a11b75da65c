"""Errors and warnings of the DAQ recording import (no rclpy).

Errors (:class:`DaqFileError`, a ``ValueError``) stop the import: unparsable or
non-finite values, wrong column count, time not strictly increasing, irregular
sampling beyond the tolerance, an implausible sample rate, bad options.
Warnings (:class:`DaqWarning`) let it finish but are reported (CLI: stderr and
``--json``) and stored in the bag's custom data: clipped samples (flat runs at
the record's maximum or at its minimum, one warning per side), header lines
that parse as numbers, publication rate above the recording rate.
Every message names the file and, where there is one, the line and the value.
"""
from __future__ import annotations


class DaqError(ValueError):
    """An import option or a recording is not usable."""


class DaqFileError(DaqError):
    """A problem at a place in a recording file."""

    def __init__(self, path, line: int | None, problem: str) -> None:
        self.path, self.line, self.problem = str(path), line, problem
        where = f'{self.path}, line {line}' if line is not None else self.path
        super().__init__(f'{where}: {problem}')


class DaqWarning(UserWarning):
    """Something suspicious in a recording that does not stop the import."""

    def __init__(self, path, line: int | None, problem: str) -> None:
        self.path, self.line, self.problem = str(path), line, problem
        where = f'{self.path}, line {line}' if line is not None else self.path
        super().__init__(f'{where}: {problem}')
