"""Errors raised by the comfort package (all :class:`~afv_interfaces.errors.InputError`)."""


from afv_interfaces.errors import InputError


class ComfortError(InputError):
    """An argument of a comfort function is outside its domain: a weighting name not in
    :data:`~.weighting.WEIGHTING_NAMES`, a sample rate not positive or too low for the
    bilinear weighting filter, a signal or spectrum empty, not finite or mis-shaped.
    """
