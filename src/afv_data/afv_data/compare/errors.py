"""Errors of the comparison: each names the file, topic or value and what was expected."""
from __future__ import annotations

from afv_interfaces.errors import InputError


class CompareError(InputError):
    """A comparison cannot be made (bad input, no overlap, rates)."""


class SignalSourceError(CompareError):
    """A bag or text file does not hold a readable acceleration series."""
