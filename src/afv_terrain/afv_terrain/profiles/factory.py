"""Build a profile from its CLI/parameter name and options."""
from __future__ import annotations

from collections.abc import Callable
from typing import Any

from .base import ProfileError, RoadProfile
from .closed_form import CosineBumps, Sinusoid
from .iso8608 import Iso8608Road
from .tabulated import load_csv_profile


def _bump(amplitude: float = 0.15, wavelength: float = 4.0, start: float = 0.0) -> CosineBumps:
    return CosineBumps(amplitude, wavelength, cycles=1, start=start, name='bump')


def _csv(path: str = '') -> RoadProfile:
    if not str(path):
        raise ProfileError('csv: path: expected the path of a CSV profile file, got an empty '
                           'string')
    return load_csv_profile(path)


# name -> (builder, accepted options). For 'bump', amplitude is the bump's height (m) and
# wavelength its length along the ground (m): one (1 - cos) wave.
_BUILDERS: dict[str, tuple[Callable[..., RoadProfile], tuple[str, ...]]] = {
    'paper-track': (CosineBumps, ('amplitude', 'wavelength', 'cycles', 'start')),
    'sinusoid': (Sinusoid, ('amplitude', 'wavelength')),
    'bump': (_bump, ('amplitude', 'wavelength', 'start')),
    'iso8608': (Iso8608Road, ('road_class', 'seed', 'length', 'band', 'grid_spacing')),
    'csv': (_csv, ('path',)),
}
PROFILE_NAMES = tuple(_BUILDERS)
PROFILE_OPTIONS = {name: options for name, (_, options) in _BUILDERS.items()}


def make_profile(name: str, **options: Any) -> RoadProfile:
    """The profile called ``name`` (one of PROFILE_NAMES) built with ``options``.

    paper-track: amplitude (A', 0.15 m), wavelength (4 m), cycles (2), start (x0, 0 m)
    sinusoid:    amplitude (A, 0.15 m), wavelength (4 m)
    bump:        amplitude (height, 0.15 m), wavelength (bump length, 4 m), start (0 m)
    iso8608:     road_class ('C'), seed (0), length (1000 m), band ((0.011, 2.83) cycles/m)
    csv:         path
    """
    if name not in _BUILDERS:
        raise ProfileError(f'profile: expected one of {", ".join(PROFILE_NAMES)}, got {name!r}')
    builder, accepted = _BUILDERS[name]
    unknown = sorted(set(options) - set(accepted))
    if unknown:
        raise ProfileError(f'{name}: unknown option(s) {", ".join(unknown)}; expected '
                           f'{", ".join(accepted)}')
    return builder(**options)
