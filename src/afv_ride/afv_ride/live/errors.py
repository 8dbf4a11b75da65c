"""Errors of the live view (subclasses of ``ValueError``, as every per-area error)."""
from __future__ import annotations

from afv_interfaces.errors import InputError


class LiveViewError(InputError):
    """The live view cannot start or cannot serve a topic; the message names the option,
    address or topic and what was expected.
    """
