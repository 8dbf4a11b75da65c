"""Closed-form profiles: the paper's (1 - cos) test track, a single bump, a steady sinusoid.

Amplitude conventions differ (ERRATA 5), so each class states its own swing.
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from .base import ProfileError, RoadProfile, check_finite, check_positive, distances

PAPER_AMPLITUDE = 0.15     # A' (m), paper section 2.2 / paper-values.yaml road_input
PAPER_WAVELENGTH = 4.0     # pitch lambda of the test track (m)
PAPER_CYCLES = 2


def _check_amplitude(value: float, source: str) -> float:
    amplitude = check_finite(value, 'amplitude', source)
    if amplitude < 0.0:
        raise ProfileError(f'{source}: amplitude: expected >= 0 m, got {value!r}')
    return amplitude


class CosineBumps(RoadProfile):
    """``cycles`` whole (1 - cos) waves on flat ground: the paper's sinusoidal test track.

    z(x) = A'/2 (1 - cos(2 pi (x - x0) / lambda)) for x0 <= x <= x0 + cycles lambda, else 0.
    It swings 0..A' (not +/-A', ERRATA 5). Every wheel samples this same ground, so wheel i
    meets it lag_i later and its window is lag_i <= t <= lag_i + cycles lambda / V (ERRATA 3).
    With x0 = 0 the front wheel starts the first wave at t = 0. The profile is C1: the slope
    is zero at both ends of the window.
    """

    def __init__(self, amplitude: float = PAPER_AMPLITUDE, wavelength: float = PAPER_WAVELENGTH,
                 cycles: int = PAPER_CYCLES, start: float = 0.0,
                 name: str = 'paper-track') -> None:
        source = name
        self.amplitude = _check_amplitude(amplitude, source)           # A' (m), peak height
        self.wavelength = check_positive(wavelength, 'wavelength', source)   # lambda (m)
        if isinstance(cycles, bool) or not isinstance(cycles, (int, np.integer)) or cycles < 1:
            raise ProfileError(f'{source}: cycles: expected an integer >= 1, got {cycles!r}')
        self.cycles = int(cycles)
        self.start = check_finite(start, 'start', source)               # x0 (m), lead-in
        self.name = name
        self.length = self.start + self.cycles * self.wavelength

    def _inside(self, x: np.ndarray) -> np.ndarray:
        return (x >= self.start) & (x <= self.length)

    def elevation(self, x: ArrayLike) -> np.ndarray:
        x = distances(x)
        phase = 2.0 * math.pi * (x - self.start) / self.wavelength
        return np.where(self._inside(x), 0.5 * self.amplitude * (1.0 - np.cos(phase)), 0.0)

    def slope(self, x: ArrayLike) -> np.ndarray:
        x = distances(x)
        wavenumber = 2.0 * math.pi / self.wavelength
        phase = wavenumber * (x - self.start)
        return np.where(self._inside(x), 0.5 * self.amplitude * wavenumber * np.sin(phase), 0.0)

    def describe(self) -> dict[str, str]:
        return {'profile': self.name, 'amplitude_m': f'{self.amplitude:g}',
                'wavelength_m': f'{self.wavelength:g}', 'cycles': str(self.cycles),
                'start_m': f'{self.start:g}', 'length_m': f'{self.length:g}',
                'swing': '0..amplitude (1 - cos form)'}


class Sinusoid(RoadProfile):
    """Endless sinusoid z(x) = A sin(2 pi x / lambda); swings +/-A (ERRATA 5)."""

    def __init__(self, amplitude: float = PAPER_AMPLITUDE,
                 wavelength: float = PAPER_WAVELENGTH) -> None:
        self.name = 'sinusoid'
        self.amplitude = _check_amplitude(amplitude, self.name)
        self.wavelength = check_positive(wavelength, 'wavelength', self.name)
        self.length = math.inf

    def elevation(self, x: ArrayLike) -> np.ndarray:
        return self.amplitude * np.sin(2.0 * math.pi * distances(x) / self.wavelength)

    def slope(self, x: ArrayLike) -> np.ndarray:
        wavenumber = 2.0 * math.pi / self.wavelength
        return self.amplitude * wavenumber * np.cos(wavenumber * distances(x))

    def describe(self) -> dict[str, str]:
        return {'profile': self.name, 'amplitude_m': f'{self.amplitude:g}',
                'wavelength_m': f'{self.wavelength:g}', 'length_m': 'inf',
                'swing': '+/-amplitude (sin form)'}
