"""Errors raised by the bag I/O core (all subclasses of ``ValueError``)."""
from __future__ import annotations

from afv_interfaces.errors import InputError


class BagError(InputError):
    """A bag could not be written or read; the message names the bag (and topic)."""


class BagExistsError(BagError):
    """The output bag path exists already; bags are never overwritten."""


class BagNotFoundError(BagError):
    """The bag path does not exist."""


class BagTruncatedError(BagError):
    """The bag is incomplete (writer killed: no metadata.yaml and/or no MCAP footer)."""


class BagTopicError(BagError):
    """The topic is missing from the bag, or carries another message type than expected."""
