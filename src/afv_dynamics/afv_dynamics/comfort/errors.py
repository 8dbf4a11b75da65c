"""Errors raised by the comfort package (all :class:`~afv_interfaces.errors.InputError`)."""


from afv_interfaces.errors import InputError


class ComfortError(InputError):
    """Base class: an argument of a comfort function is outside its domain."""


class UnknownWeightingError(ComfortError):
    """The weighting name is not one of :data:`~.weighting.WEIGHTING_NAMES`."""


class SampleRateError(ComfortError):
    """The sample rate is not positive, or too low for the bilinear weighting filter."""


class SignalError(ComfortError):
    """The acceleration signal or spectrum is empty, not finite, or mis-shaped."""
