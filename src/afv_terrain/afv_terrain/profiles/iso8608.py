"""ISO 8608 random road profiles, synthesised from the displacement PSD.

Gd(n) = Gd(n0) (n / n0)^-w with n0 = 0.1 cycles/m and waviness w = 2; Gd(n0) is the class's
geometric mean (data/iso8608_classes.csv, a copy of shared/reference/iso/iso8608_classes.csv).

Synthesis (sum of sinusoids with random phases, evaluated by IFFT): lines n_k = k / L over the
band [n1, n2]; line k carries the PSD integrated over its share of the band (the band is split
at the midpoints between lines), so the variance equals the closed form
sigma^2 = Gd(n0) n0^2 (1/n1 - 1/n2) for w = 2. The elevation and the slope (from the same
spectral lines, multiplied by i 2 pi n) are computed on a fine grid with ``irfft`` and joined
by a cubic Hermite spline, which matches both at every grid point; ``slope`` is that spline's
derivative, so it is consistent with ``elevation``. The road is periodic with period L.
"""
from __future__ import annotations

import csv
import functools
import math
from dataclasses import dataclass
from importlib import resources

import numpy as np
from numpy.typing import ArrayLike

from .base import ProfileError, RoadProfile, check_positive, distances

REFERENCE_FREQUENCY = 0.1          # n0 (cycles/m)
WAVINESS = 2.0                     # w
DEFAULT_BAND = (0.011, 2.83)       # cycles/m, the usual ISO 8608 range
DEFAULT_LENGTH = 1000.0            # m
DEFAULT_GRID_SPACING = 0.01        # m, at most; ~35 points per shortest wavelength (0.35 m)
ROAD_CLASSES = tuple('ABCDEFGH')


@dataclass(frozen=True)
class RoadClass:
    """One ISO 8608 class: geometric-mean Gd(n0) (m^3) and its tabulated r.m.s. (m)."""

    letter: str
    displacement_psd_n0: float     # Gd(n0), m^3
    rms_band_0011_283: float       # r.m.s. over 0.011..2.83 cycles/m, m


@functools.lru_cache(maxsize=1)
def road_classes() -> dict[str, RoadClass]:
    """The class table shipped with the package, by letter."""
    table = resources.files('afv_terrain.profiles') / 'data' / 'iso8608_classes.csv'
    with table.open(encoding='utf-8') as stream:
        rows = list(csv.DictReader(stream))
    return {row['class']: RoadClass(row['class'], float(row['Gd_n0_geomean_1e-6m3']) * 1e-6,
                                    float(row['rms_mm_n_0.011-2.83']) * 1e-3)
            for row in rows}


def road_class_by_letter(letter: str) -> RoadClass:
    """The class named by ``letter`` (A..H, case-insensitive)."""
    key = str(letter).strip().upper()
    classes = road_classes()
    if key not in classes:
        raise ProfileError(f'iso8608: road_class: expected one of {"".join(ROAD_CLASSES)}, '
                           f'got {letter!r}')
    return classes[key]


def displacement_psd(n: ArrayLike, displacement_psd_n0: float,
                     waviness: float = WAVINESS) -> np.ndarray:
    """Gd(n) = Gd(n0) (n / n0)^-w in m^3 (n in cycles/m)."""
    return displacement_psd_n0 * (np.asarray(n, dtype=float) / REFERENCE_FREQUENCY) ** -waviness


def _psd_integral(low: np.ndarray, high: np.ndarray, displacement_psd_n0: float,
                  waviness: float) -> np.ndarray:
    """Closed-form integral of Gd(n) dn from ``low`` to ``high`` (m^2)."""
    n0 = REFERENCE_FREQUENCY
    if math.isclose(waviness, 1.0):
        return displacement_psd_n0 * n0 * np.log(high / low)
    exponent = 1.0 - waviness
    return displacement_psd_n0 * n0 ** waviness * (high ** exponent - low ** exponent) / exponent


def band_rms(displacement_psd_n0: float, band: tuple[float, float] = DEFAULT_BAND,
             waviness: float = WAVINESS) -> float:
    """R.m.s. elevation (m) over ``band``; for w = 2, sqrt(Gd(n0) n0^2 (1/n1 - 1/n2))."""
    low, high = np.asarray(band[:1], float), np.asarray(band[1:], float)
    return float(np.sqrt(_psd_integral(low, high, displacement_psd_n0, waviness))[0])


class Iso8608Road(RoadProfile):
    """A seeded, reproducible ISO 8608 random road of ``length`` m (periodic beyond it)."""

    def __init__(self, road_class: str = 'C', seed: int = 0, length: float = DEFAULT_LENGTH,
                 band: tuple[float, float] = DEFAULT_BAND,
                 grid_spacing: float = DEFAULT_GRID_SPACING, waviness: float = WAVINESS) -> None:
        source = 'iso8608'
        self.name = 'iso8608'
        self.road_class = road_class_by_letter(road_class)
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ProfileError(f'{source}: seed: expected an integer >= 0, got {seed!r}')
        self.seed = int(seed)
        self.length = check_positive(length, 'length', source)
        low = check_positive(band[0], 'band[0]', source)
        high = check_positive(band[1], 'band[1]', source)
        if high <= low:
            raise ProfileError(f'{source}: band: expected n1 < n2, got {tuple(band)!r}')
        if self.length * low < 1.0:
            raise ProfileError(f'{source}: length: {self.length:g} m is shorter than the longest '
                               f'wavelength of the band, 1/n1 = {1.0 / low:g} m')
        self.band = (low, high)
        self.waviness = float(waviness)
        spacing = check_positive(grid_spacing, 'grid_spacing', source)

        # Spectral lines n_k = k / L inside the band, each with its share of the band's power.
        first, last = math.ceil(low * self.length), math.floor(high * self.length)
        index = np.arange(first, last + 1)
        self.frequencies = index / self.length                               # n_k, cycles/m
        edges = np.concatenate(([low], 0.5 * (self.frequencies[1:] + self.frequencies[:-1]),
                                [high]))
        power = _psd_integral(edges[:-1], edges[1:], self.road_class.displacement_psd_n0,
                              self.waviness)
        self.amplitudes = np.sqrt(2.0 * power)                               # m
        self.phases = np.random.default_rng(self.seed).uniform(0.0, 2.0 * math.pi, index.size)

        # irfft on N points: bin k holds N/2 a_k e^{i phi_k}, giving
        # sum_k a_k cos(2 pi n_k x + phi_k).
        points = 1 << max(int(math.ceil(math.log2(self.length / spacing))),
                          int(math.ceil(math.log2(2 * last + 2))))
        spectrum = np.zeros(points // 2 + 1, dtype=complex)
        spectrum[index] = 0.5 * points * self.amplitudes * np.exp(1j * self.phases)
        elevation = np.fft.irfft(spectrum, n=points)
        slope = np.fft.irfft(spectrum * (2j * math.pi * np.arange(spectrum.size) / self.length),
                             n=points)
        grid = np.arange(points + 1) * (self.length / points)
        # imported here: the terrain settings read ROAD_CLASSES, the CLI without scipy
        from scipy.interpolate import CubicHermiteSpline
        self._spline = CubicHermiteSpline(grid, np.append(elevation, elevation[0]),
                                          np.append(slope, slope[0]))

    def elevation(self, x: ArrayLike) -> np.ndarray:
        return self._spline(np.mod(distances(x), self.length))

    def slope(self, x: ArrayLike) -> np.ndarray:
        return self._spline(np.mod(distances(x), self.length), 1)

    def sum_of_sinusoids(self, x: ArrayLike, derivative: bool = False) -> np.ndarray:
        """Direct evaluation of the line sum (slow, exact): a check on the IFFT path."""
        x = distances(x)
        angle = 2.0 * math.pi * np.multiply.outer(x, self.frequencies) + self.phases
        if derivative:
            return -(np.sin(angle) @ (2.0 * math.pi * self.frequencies * self.amplitudes))
        return np.cos(angle) @ self.amplitudes

    def describe(self) -> dict[str, str]:
        rms_m = band_rms(self.road_class.displacement_psd_n0, self.band, self.waviness)
        return {'profile': self.name, 'road_class': self.road_class.letter,
                'Gd_n0_m3': f'{self.road_class.displacement_psd_n0:g}',
                'seed': str(self.seed), 'length_m': f'{self.length:g}',
                'band_cycles_per_m': f'{self.band[0]:g}..{self.band[1]:g}',
                'rms_m': f'{rms_m:.6g}'}
