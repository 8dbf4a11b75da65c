"""ISO 2631-1 Annex C.2.3 comfort reactions to a weighted r.m.s. (public transport)."""
from __future__ import annotations

import math

from .errors import ComfortError

# The standard's bands (m/s^2) overlap on purpose: reactions depend on more than a_w.
COMFORT_REACTION_BANDS: tuple[tuple[str, float, float], ...] = (
    ('not uncomfortable', 0.0, 0.315),
    ('a little uncomfortable', 0.315, 0.63),
    ('fairly uncomfortable', 0.5, 1.0),
    ('uncomfortable', 0.8, 1.6),
    ('very uncomfortable', 1.25, 2.5),
    ('extremely uncomfortable', 2.0, math.inf),
)

# Non-overlapping simplification: label i holds for CUT_POINTS[i-1] <= a_w < CUT_POINTS[i].
COMFORT_REACTION_CUT_POINTS: tuple[float, ...] = (0.315, 0.63, 1.0, 1.6, 2.5)
COMFORT_REACTION_LABELS: tuple[str, ...] = tuple(band[0] for band in COMFORT_REACTION_BANDS)


def _check(weighted_rms: float) -> float:
    value = float(weighted_rms)
    if not math.isfinite(value) or value < 0.0:
        raise ComfortError(f'weighted r.m.s. = {value} m/s^2; expected a finite value >= 0')
    return value


def comfort_reaction(weighted_rms: float) -> str:
    """One comfort label for a_w (m/s^2), from the non-overlapping cut points.

    The cut points 0.315, 0.63, 1.0, 1.6, 2.5 m/s^2 simplify the standard's overlapping
    bands (see :func:`comfort_reactions`); a value on a cut point takes the higher label.
    """
    value = _check(weighted_rms)
    index = sum(value >= cut for cut in COMFORT_REACTION_CUT_POINTS)
    return COMFORT_REACTION_LABELS[index]


def comfort_reactions(weighted_rms: float) -> tuple[str, ...]:
    """Every label whose (overlapping) ISO 2631-1 Annex C band contains a_w (m/s^2)."""
    value = _check(weighted_rms)
    return tuple(label for label, low, high in COMFORT_REACTION_BANDS if low <= value < high)
