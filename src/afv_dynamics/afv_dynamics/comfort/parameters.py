"""ISO 2631-1 Annex A / ISO 8041-1 Table 3 parameters of the analogue weightings.

A corner frequency of ``inf`` removes that factor (ISO 8041-1 convention). K = 1 for every
weighting listed here; the band-limiting Q1 = Q2 = 1/sqrt(2) are fixed in :mod:`.weighting`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import ComfortError

INF = math.inf


@dataclass(frozen=True)
class WeightingParameters:
    """Corner frequencies f1..f6 (Hz) and quality factors Q4..Q6 of one weighting.

    f1, f2: band-limiting high-pass and low-pass; f3, f4, Q4: a-v transition;
    f5, Q5, f6, Q6: upward step.
    """

    f1: float
    f2: float
    f3: float = INF
    f4: float = INF
    q4: float = math.nan
    f5: float = INF
    q5: float = math.nan
    f6: float = INF
    q6: float = math.nan


WEIGHTING_PARAMETERS: dict[str, WeightingParameters] = {
    # z: seat, standing, recumbent (health, comfort, perception)
    'Wk': WeightingParameters(0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),
    # x, y: seat, standing; recumbent horizontal
    'Wd': WeightingParameters(0.4, 100.0, 2.0, 2.0, 0.63),
    # z: motion sickness (0.1..0.5 Hz); no a-v numerator (f3 = inf)
    'Wf': WeightingParameters(0.08, 0.63, INF, 0.25, 0.86, 0.0625, 0.80, 0.10, 0.80),
    # x: seat-back
    'Wc': WeightingParameters(0.4, 100.0, 8.0, 8.0, 0.63),
    # rotational rx, ry, rz
    'We': WeightingParameters(0.4, 100.0, 1.0, 1.0, 0.63),
    # x: recumbent head
    'Wj': WeightingParameters(0.4, 100.0, INF, INF, math.nan, 3.75, 0.91, 5.32, 0.91),
    # ISO 8041-1 band-limiting filter alone (used by its Table 8 test signals)
    'band-limiting': WeightingParameters(0.4, 100.0),
}

WEIGHTING_NAMES: tuple[str, ...] = tuple(WEIGHTING_PARAMETERS)

_BY_LOWER_NAME = {name.lower(): name for name in WEIGHTING_NAMES}


def canonical_name(name: str) -> str:
    """Return the canonical spelling of a weighting name ('wk' -> 'Wk').

    Raises
    ------
    ComfortError
        If ``name`` is not a known weighting.
    """
    try:
        return _BY_LOWER_NAME[str(name).lower()]
    except KeyError:
        raise ComfortError(
            f'weighting {name!r} is unknown; expected one of {", ".join(WEIGHTING_NAMES)}'
        ) from None


def weighting_parameters(name: str) -> WeightingParameters:
    """Return the analogue parameters of the weighting ``name`` (case-insensitive)."""
    return WEIGHTING_PARAMETERS[canonical_name(name)]


#: W, NRMM ride-limiting average absorbed power (:mod:`.absorbed_power`; here, without
#: scipy, for the ride-limit criteria the CLI's parser reads).
NRMM_RIDE_LIMIT_POWER = 6.0

# fs / f2 below which the bilinear weighting leaves the ISO 8041-1 tolerance (500 Hz for
# f2 = 100 Hz, README §1.3; the warping error scales with f / fs, hence the ratio).
MINIMUM_RATE_PER_LOW_PASS_CORNER = 5.0


def minimum_sample_rate(name: str) -> float:
    """Lowest sample rate (Hz) accepted by :func:`.weighting.weighting_sos` for ``name``
    (here, without scipy: the run settings' range reads it).
    """
    return MINIMUM_RATE_PER_LOW_PASS_CORNER * weighting_parameters(name).f2
